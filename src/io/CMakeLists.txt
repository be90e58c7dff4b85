eogs_add_module(NAME io
  SRCS
    gdal_raii.cc
    raster_io.cc
    scene_manifest.cc
  PUBLIC eogs_util
  PRIVATE GDAL::GDAL nlohmann_json::nlohmann_json)
