find_package(CGAL REQUIRED)
eogs_add_module(NAME mesh
  SRCS triangle_mesh.cc mesh_cleanup.cc ply_io.cc gltf_io.cc dsm_from_mesh.cc
  PUBLIC eogs_io eogs_util Eigen3::Eigen
  PRIVATE CGAL::CGAL nlohmann_json::nlohmann_json)
# tinygltf's header has unused parameters and old-style casts; keep the module's warnings on our
# code only.
set_source_files_properties(gltf_io.cc PROPERTIES COMPILE_OPTIONS "-Wno-old-style-cast;-Wno-unused-parameter;-Wno-shadow")
# GCC 12's false -Wmaybe-uninitialized in Eigen's AVX-512 kernels (see src/camera/CMakeLists.txt).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(eogs_mesh PRIVATE -Wno-maybe-uninitialized)
endif()
