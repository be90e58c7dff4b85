eogs_add_module(NAME eval
  SRCS registration.cc
       dsm_metrics.cc
       dsm_evaluation.cc
       eval_report.cc
  PUBLIC eogs_io eogs_util
  PRIVATE nlohmann_json::nlohmann_json)
