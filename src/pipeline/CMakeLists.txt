eogs_add_module(NAME pipeline
  SRCS prepare.cc
  PUBLIC eogs_match eogs_io eogs_camera eogs_util
  PRIVATE nlohmann_json::nlohmann_json)
