eogs_add_module(NAME io
  SRCS gdal_raii.cc
  PUBLIC eogs_util
  PRIVATE GDAL::GDAL)
