eogs_add_module(NAME io
  SRCS
    gdal_raii.cc
    scene_manifest.cc
    raster_io.cc
  PUBLIC eogs_util
  PRIVATE GDAL::GDAL nlohmann_json::nlohmann_json)
