add_executable(eogs
  main.cc
  commands.cc
  version_command.cc
  bench_command.cc)
target_link_libraries(eogs PRIVATE eogs_util eogs_splat nlohmann_json::nlohmann_json CLI11::CLI11 GDAL::GDAL PROJ::proj eogs_warnings
                                   eogs_flags)
target_include_directories(eogs PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
