#include "jax_crop.h"

#include "jax_manifest.h"

#include "camera/pixel_convention.h"
#include "camera/sun_camera.h"
#include "io/image_info.h"
#include "util/error.h"

#include <gdal.h>

#include <cmath>
#include <cstdint>
#include <vector>

namespace eogs::test {

io::SceneManifest MakeJaxCropManifest(const std::filesystem::path& jax_dir,
                                      const std::filesystem::path& out_dir,
                                      int crop_px,
                                      int num_train_views,
                                      double center_height_m,
                                      double box_half_m) {
  io::SceneManifest m = train::testing::MakeJaxManifest(jax_dir);
  std::filesystem::create_directories(out_dir);
  const Eigen::Vector3d center(0.0, 0.0, center_height_m / m.frame.scale_m);
  int kept = 0;
  for (io::ManifestView& v : m.views) {
    if (v.split != "train" || kept == num_train_views) {
      v.split = "unused";
      continue;
    }
    ++kept;
    const Eigen::Vector3d uva = v.camera.Project(center);
    const int col0 = static_cast<int>(
        std::lround(camera::PixelFromNormalized(uva[0], v.camera.width) - crop_px / 2));
    const int row0 = static_cast<int>(
        std::lround(camera::PixelFromNormalized(uva[1], v.camera.height) - crop_px / 2));
    if (col0 < 0 || row0 < 0 || col0 + crop_px > v.width || row0 + crop_px > v.height)
      throw InputError("test: crop outside view " + v.name);
    const util::ImageF dn = io::ReadImagePixels(v.image_path).dn;
    const std::string path = (out_dir / (v.name + ".tif")).string();
    GDALDatasetH ds = GDALCreate(GDALGetDriverByName("GTiff"),
                                 path.c_str(),
                                 crop_px,
                                 crop_px,
                                 dn.channels(),
                                 GDT_Byte,
                                 nullptr);
    if (!ds) throw IoError("test: cannot create '" + path + "'");
    std::vector<std::uint8_t> row(crop_px);
    for (int c = 0; c < dn.channels(); ++c) {
      GDALRasterBandH band = GDALGetRasterBand(ds, c + 1);
      for (int y = 0; y < crop_px; ++y) {
        for (int x = 0; x < crop_px; ++x)
          row[x] = static_cast<std::uint8_t>(dn.at(c, row0 + y, col0 + x));
        if (GDALRasterIO(
                band, GF_Write, 0, y, crop_px, 1, row.data(), crop_px, 1, GDT_Byte, 0, 0) !=
            CE_None)
          throw IoError("test: cannot write '" + path + "'");
      }
    }
    GDALClose(ds);
    v.image_path = path;
    v.width = v.height = crop_px;
    v.camera = train::testing::CropCamera(v.camera, col0, row0, crop_px, crop_px);
    const camera::SunCamera sun =
        camera::MakeSunCamera(v.camera, v.sun.azimuth_deg, v.sun.elevation_deg);
    v.sun_camera = sun.camera;
    v.sun_direction_world = sun.direction_world;
  }
  const double half = box_half_m / m.frame.scale_m;
  m.frame.min_world.head<2>() = Eigen::Vector2d(-half, -half);
  m.frame.max_world.head<2>() = Eigen::Vector2d(half, half);
  io::WriteSceneManifest(m, (out_dir / "scene.json").string());
  return m;
}

}  // namespace eogs::test
