// Test helper: JAX_068 training views cropped to square windows about the projection of the
// scene centre AT A GIVEN HEIGHT (the train helper's MakeCroppedJaxManifest centres them at
// h = 0 m, about 25 m above JAX_068's ground, so that oblique windows miss one another there by
// 10 m or more), written as 8-bit GeoTIFFs with cropped affine and sun cameras and the frame's
// box shrunk to a square about the centre. Writes out_dir/scene.json; needs GDALAllRegister().
#pragma once

#include "io/scene_manifest.h"

#include <filesystem>

namespace eogs::test {

io::SceneManifest MakeJaxCropManifest(const std::filesystem::path& jax_dir,
                                      const std::filesystem::path& out_dir,
                                      int crop_px,
                                      int num_train_views,
                                      double center_height_m,
                                      double box_half_m);

}  // namespace eogs::test
