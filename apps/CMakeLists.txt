add_executable(eogs
  main.cc
  commands.cc
  info_command.cc
  version_command.cc
  train_command.cc
  eval_command.cc)
target_link_libraries(eogs PRIVATE eogs_io eogs_util CLI11::CLI11 GDAL::GDAL PROJ::proj eogs_warnings
                                   eogs_flags)
target_include_directories(eogs PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(eogs PRIVATE eogs_eval)
target_link_libraries(eogs PRIVATE eogs_train)
