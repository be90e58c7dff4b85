eogs_add_module(NAME synth
  SRCS
    scene.cc
    pushbroom_camera.cc
    rpc_fit.cc
    render.cc
    synthetic_dataset.cc
  PUBLIC eogs_camera eogs_io eogs_util Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json)
# GCC 12 false positive inside Eigen's AVX-512 kernels (GCC bug 105593), as in camera/.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(eogs_synth PRIVATE -Wno-maybe-uninitialized)
endif()
