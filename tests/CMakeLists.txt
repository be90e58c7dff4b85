set(EOGS_BINARY $<TARGET_FILE:eogs>)
# Debian's python3, for which python3-qgis and python3-gdal's osgeo_utils are built (another
# python3 may come first on PATH).
find_program(EOGS_DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
configure_file(support/test_paths.h.in ${CMAKE_CURRENT_BINARY_DIR}/support/test_paths.h.tmp @ONLY)
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/support/test_paths.h
     INPUT ${CMAKE_CURRENT_BINARY_DIR}/support/test_paths.h.tmp)

add_library(eogs_test_support STATIC support/test_support.cc)
target_include_directories(eogs_test_support PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/support ${CMAKE_CURRENT_BINARY_DIR}/support)
target_link_libraries(eogs_test_support PUBLIC GTest::gtest eogs_flags)
add_dependencies(eogs_test_support eogs)

# Unit suites mirror src/ one to one.
eogs_add_test(MODULE util
  SRCS unit/util/parallel_test.cc unit/util/check_test.cc
  LIBS eogs_util)

eogs_add_test(MODULE io
  SRCS
    unit/io/image_info_test.cc
    unit/io/metadata_text_test.cc
    unit/io/raster_io_test.cc
    unit/io/image_writer_test.cc
    unit/io/scene_manifest_test.cc
  LIBS eogs_io GDAL::GDAL nlohmann_json::nlohmann_json)

eogs_add_test(MODULE splat
  SRCS unit/splat/gaussian_model_test.cc unit/splat/rasterizer_test.cc
       unit/splat/bilinear_sampler_test.cc
  LIBS eogs_splat)

# The binary's behaviour: help, usage errors, exit codes, messages.
eogs_add_test(MODULE cli LABEL cli
  SRCS cli/cli_test.cc cli/info_cli_test.cc cli/conventions_cli_test.cc
  LIBS eogs_util eogs_io GDAL::GDAL nlohmann_json::nlohmann_json)

eogs_add_test(MODULE camera
  SRCS unit/camera/jax_views.cc
       unit/camera/rpc_model_test.cc
       unit/camera/pixel_convention_test.cc
       unit/camera/affine_camera_test.cc
       unit/camera/local_frame_test.cc
       unit/camera/scene_frame_test.cc
       unit/camera/affine_fit_test.cc
       unit/camera/sun_camera_test.cc
       unit/camera/triangulation_test.cc
  LIBS eogs_camera GDAL::GDAL GeographicLib::GeographicLib nlohmann_json::nlohmann_json)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # False -Wmaybe-uninitialized in Eigen's AVX-512 kernels, see src/camera/CMakeLists.txt.
  target_compile_options(eogs_camera_test PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)
endif()

eogs_add_test(MODULE flow
  SRCS unit/flow/image_shift_test.cc
  LIBS eogs_flow eogs_io GDAL::GDAL)

eogs_add_test(MODULE train
  SRCS
    unit/train/adam_test.cc
    unit/train/appearance_test.cc
    unit/train/banded_scatter_test.cc
    unit/train/densification_test.cc
    unit/train/early_stopping_test.cc
    unit/train/eogspp_training_test.cc
    unit/train/flow_pointing_test.cc
    unit/train/initialization_test.cc
    unit/train/iteration_gradient_test.cc
    unit/train/jax_manifest.cc
    unit/train/jax_training_test.cc
    unit/train/losses_test.cc
    unit/train/train_options_test.cc
    unit/train/trainer_test.cc
    unit/train/training_scene_test.cc
    unit/train/training_targets_test.cc
    unit/train/view_consistency_test.cc
  LIBS eogs_train nlohmann_json::nlohmann_json GDAL::GDAL)

# Benchmark helper: the JAX_068 manifest with the LiDAR height range (until `eogs prepare`).
add_executable(eogs_train_make_jax_manifest
  unit/train/make_jax_manifest_main.cc unit/train/jax_manifest.cc)
target_include_directories(eogs_train_make_jax_manifest PRIVATE unit/train)
target_link_libraries(eogs_train_make_jax_manifest PRIVATE eogs_train GDAL::GDAL eogs_warnings)

eogs_add_test(MODULE eval
  SRCS unit/eval/registration_test.cc unit/eval/dsm_metrics_test.cc
       unit/eval/dsm_evaluation_test.cc
  LIBS eogs_eval eogs_io GDAL::GDAL)

# `eogs eval` as a user meets it: outputs, schema, exit codes and messages on bad input.
eogs_add_test(MODULE eval_cli LABEL cli
  SRCS cli/eval_cli_test.cc
  LIBS eogs_io GDAL::GDAL nlohmann_json::nlohmann_json)
eogs_add_test(MODULE synth
  SRCS unit/synth/synth_test.cc
  LIBS eogs_synth eogs_io eogs_camera GDAL::GDAL)

eogs_add_test(MODULE match
  SRCS unit/match/jax_tie_points_test.cc unit/match/tracks_test.cc
  LIBS eogs_match eogs_io eogs_camera GDAL::GDAL)

eogs_add_test(MODULE pipeline
  SRCS unit/pipeline/prepare_test.cc
  LIBS eogs_pipeline eogs_synth GDAL::GDAL)

eogs_add_test(MODULE prepare_cli LABEL cli
  SRCS cli/prepare_cli_test.cc
  LIBS eogs_util)
eogs_add_test(MODULE mesh
  SRCS unit/mesh/mesh_cleanup_test.cc
  LIBS eogs_mesh eogs_fusion)
eogs_add_test(MODULE fusion
  SRCS unit/fusion/box_scene.cc unit/fusion/tsdf_test.cc
  LIBS eogs_fusion eogs_mesh eogs_io)

# `eogs train` as a user meets it: outputs, resume, exit codes and messages on bad input.
eogs_add_test(MODULE train_cli LABEL cli
  SRCS cli/train_cli_test.cc unit/train/jax_manifest.cc
  LIBS eogs_train GDAL::GDAL nlohmann_json::nlohmann_json)
target_include_directories(eogs_train_cli_test PRIVATE unit/train)

# What a short real pipeline writes, as other tools read it: schemas, COG layout, metadata.
eogs_add_test(MODULE products_cli LABEL cli
  SRCS cli/products_cli_test.cc unit/train/jax_manifest.cc
  LIBS eogs_train GDAL::GDAL nlohmann_json::nlohmann_json)
target_include_directories(eogs_products_cli_test PRIVATE unit/train)

# Benchmark (run on purpose, not a test): time of the training-loss phase on JAX-sized views.
add_executable(eogs_train_losses_bench unit/train/train_losses_bench.cc)
target_link_libraries(eogs_train_losses_bench PRIVATE eogs_train eogs_warnings)

eogs_add_test(MODULE dsm
  SRCS unit/dsm/flatten_test.cc unit/dsm/nadir_points_test.cc unit/dsm/dsm_product_test.cc
       unit/dsm/fused_products_test.cc
  LIBS eogs_dsm GDAL::GDAL nlohmann_json::nlohmann_json)

# `eogs dsm` / `eogs render` / `eogs mesh` as a user meets them: outputs, exit codes and messages.
eogs_add_test(MODULE dsm_cli LABEL cli
  SRCS cli/dsm_cli_test.cc cli/fusion_cli_test.cc
  LIBS eogs_dsm GDAL::GDAL nlohmann_json::nlohmann_json)
target_include_directories(eogs_dsm_cli_test PRIVATE unit/dsm)

# `eogs run` end to end on a small synthetic scene: products, report, skipping, resumption.
eogs_add_test(MODULE run_cli LABEL cli
  SRCS cli/run_cli_test.cc
  LIBS eogs_io GDAL::GDAL nlohmann_json::nlohmann_json)

# End to end on real and synthetic data (minutes): training, DSM, accuracy.
eogs_add_test(MODULE integration LABEL integration
  SRCS integration/jax_crop_dsm_test.cc integration/synth_dsm_test.cc integration/synth_flow_test.cc
       integration/jax_crop.cc integration/research_manifest.cc unit/train/jax_manifest.cc
  LIBS eogs_dsm eogs_eval GDAL::GDAL nlohmann_json::nlohmann_json)
target_include_directories(eogs_integration_test PRIVATE unit/train integration)
# A UTM rectangle of JAX_068 as its own small scene, for accuracy experiments in minutes
# (integration/jax_aoi_experiment.sh).
add_executable(eogs_make_jax_aoi_manifest
  integration/make_jax_aoi_main.cc integration/jax_crop.cc unit/train/jax_manifest.cc)
target_include_directories(eogs_make_jax_aoi_manifest PRIVATE unit/train integration)
target_link_libraries(eogs_make_jax_aoi_manifest PRIVATE eogs_train GDAL::GDAL eogs_warnings)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # False -Wmaybe-uninitialized in Eigen's AVX-512 kernels, see src/camera/CMakeLists.txt.
  foreach(target eogs_dsm_test eogs_dsm_cli_test eogs_integration_test
                 eogs_make_jax_aoi_manifest)
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)
  endforeach()
endif()

# The QGIS Processing scripts (qgis-scripts/) in real QGIS, headless: registration,
# processing.run of the evaluation on JAX_068, loaded and styled outputs, errors, cancel; the
# rendering and the main job (eogs run, shortened) on small synthetic scenes.
# Skips (exit 77, saying why) without the JAX_068 data.
add_test(NAME qgis/ProcessingScripts
  COMMAND ${EOGS_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/qgis/qgis_processing_test.py
          --eogs $<TARGET_FILE:eogs> --source ${PROJECT_SOURCE_DIR} --data ${EOGS_DATA_DIR})
set_tests_properties(qgis/ProcessingScripts PROPERTIES
  LABELS qgis SKIP_RETURN_CODE 77 TIMEOUT 600 ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
# Benchmark (not a test): cost of the flow pointing correction at JAX_068 resolution.
add_executable(eogs_flow_bench unit/flow/flow_bench.cc)
target_link_libraries(eogs_flow_bench PRIVATE eogs_flow eogs_io GDAL::GDAL eogs_warnings)
