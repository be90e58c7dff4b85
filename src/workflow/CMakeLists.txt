eogs_add_module(NAME workflow
  SRCS run_pipeline.cc run_state.cc
  PUBLIC eogs_dsm eogs_eval eogs_pipeline eogs_train eogs_io eogs_util
  PRIVATE nlohmann_json::nlohmann_json)
# GCC 12's false -Wmaybe-uninitialized in Eigen's AVX-512 kernels (see src/camera/CMakeLists.txt).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(eogs_workflow PRIVATE -Wno-maybe-uninitialized)
endif()
