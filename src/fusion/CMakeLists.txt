eogs_add_module(NAME fusion
  SRCS range_image.cc tsdf_volume.cc marching_cubes.cc tsdf_dsm.cc
  PUBLIC eogs_mesh eogs_io eogs_camera eogs_util Eigen3::Eigen)
# GCC 12's false -Wmaybe-uninitialized in Eigen's AVX-512 kernels (see src/camera/CMakeLists.txt).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(eogs_fusion PRIVATE -Wno-maybe-uninitialized)
endif()
