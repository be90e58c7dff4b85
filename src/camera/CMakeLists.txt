eogs_add_module(NAME camera
  SRCS rpc_model.cc local_frame.cc scene_frame.cc affine_fit.cc sun_camera.cc triangulation.cc
  PUBLIC eogs_util Eigen3::Eigen
  PRIVATE PROJ::proj GeographicLib::GeographicLib)
# GCC 12 reports a false -Wmaybe-uninitialized (-Wuninitialized with sanitizers) inside Eigen's
# AVX-512 kernels (-march=native on an AVX-512 machine; GCC bug 105593, fixed in GCC 13), which
# -Werror turns into a build failure.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(eogs_camera PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)
endif()
