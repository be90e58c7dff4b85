# The eogs binary: one source per command, one link line per library module it calls.
add_executable(eogs
  main.cc
  commands.cc
  bench_command.cc
  dsm_command.cc
  eval_command.cc
  info_command.cc
  json_usage.cc
  output_options.cc
  mesh_command.cc
  prepare_command.cc
  render_command.cc
  run_command.cc
  synth_command.cc
  train_command.cc
  version_command.cc)
target_include_directories(eogs PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(eogs PRIVATE CLI11::CLI11 GDAL::GDAL PROJ::proj nlohmann_json::nlohmann_json)
target_link_libraries(eogs PRIVATE eogs_warnings eogs_flags)
target_link_libraries(eogs PRIVATE eogs_util)
target_link_libraries(eogs PRIVATE eogs_io)
target_link_libraries(eogs PRIVATE eogs_eval)
target_link_libraries(eogs PRIVATE eogs_splat)
target_link_libraries(eogs PRIVATE eogs_synth)
target_link_libraries(eogs PRIVATE eogs_pipeline)
target_link_libraries(eogs PRIVATE eogs_train)
target_link_libraries(eogs PRIVATE eogs_dsm)
target_link_libraries(eogs PRIVATE eogs_workflow)
