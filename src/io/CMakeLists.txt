eogs_add_module(NAME io
  SRCS
    dataset_json.cc
    gdal_config.cc
    gdal_raii.cc
    image_info.cc
    image_writer.cc
    metadata_text.cc
    raster_io.cc
    rpc_io.cc
    scene_manifest.cc
    sun_io.cc
  PUBLIC eogs_camera eogs_util
  PRIVATE GDAL::GDAL nlohmann_json::nlohmann_json)
