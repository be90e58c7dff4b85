eogs_add_module(NAME io
  SRCS
    gdal_raii.cc
    raster_io.cc
    scene_manifest.cc
    metadata_text.cc
    rpc_io.cc
    sun_io.cc
    dataset_json.cc
    image_info.cc
  PUBLIC eogs_util
  PRIVATE GDAL::GDAL nlohmann_json::nlohmann_json)
