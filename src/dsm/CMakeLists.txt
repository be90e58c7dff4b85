eogs_add_module(NAME dsm
  SRCS
    dsm_product.cc
    export_shifts.cc
    flatten.cc
    fused_products.cc
    nadir_points.cc
    render_products.cc
    view_altitude_maps.cc
  PUBLIC eogs_fusion eogs_mesh eogs_train eogs_io eogs_camera eogs_util
  PRIVATE eogs_flow nlohmann_json::nlohmann_json GDAL::GDAL)
# False -Wmaybe-uninitialized in Eigen's AVX-512 kernels with GCC 12, see src/camera/CMakeLists.txt.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(eogs_dsm PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)
endif()
