eogs_add_module(NAME io
  SRCS gdal_raii.cc
       raster_io.cc
  PUBLIC eogs_util
  PRIVATE GDAL::GDAL)
