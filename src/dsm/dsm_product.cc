#include "dsm/dsm_product.h"

#include "dsm/nadir_points.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/version.h"

#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <string>

namespace eogs::dsm {
namespace {

using Json = nlohmann::json;

std::string UtcNow() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

std::string Num(double v) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.10g", v);
  return text;
}

}  // namespace

void DsmOptions::Check() const {
  if (method != "nadir") {
    throw ConfigError("dsm: method '" + method +
                      "' is not available; expected nadir (--method=" + method + ")");
  }
  if (!(cell_size_m > 0) || !std::isfinite(cell_size_m)) {
    throw ConfigError("dsm: cell size must be a positive number of metres (--cell-size=" +
                      Num(cell_size_m) + ")");
  }
  if (bounds_m) {
    const auto& b = *bounds_m;
    GridFromBounds(b[0], b[1], b[2], b[3], cell_size_m);  // throws on a bad extent
  }
}

DsmProduct MakeDsm(const train::TrainedRun& run,
                   const DsmOptions& options,
                   const util::ProgressFn& progress) {
  options.Check();
  const std::string report_path =
      (std::filesystem::path(run.run_dir) / "train_report.json").string();
  if (!run.manifest) {
    throw InputError(
        "dsm: the run's scene manifest " +
        (run.scene_manifest_path.empty() ? std::string("is not recorded")
                                         : "'" + run.scene_manifest_path + "' does not exist") +
        "; expected the scene.json the run was trained on (scene_manifest) [" + report_path + "]");
  }
  const io::SceneManifest& manifest = *run.manifest;
  const camera::AffineCamera& nadir = manifest.nadir;
  if (nadir.width <= 0 || nadir.height <= 0) {
    throw InputError(
        "dsm: the scene manifest has no nadir camera raster; expected a positive "
        "size (nadir.width=" +
        std::to_string(nadir.width) + ") [" + run.scene_manifest_path + "]");
  }
  if (progress && !progress(0.0, "nadir render")) throw Error("dsm: cancelled");
  const train::AppearanceRender render =
      train::RenderWithAppearance(run, nadir, std::nullopt, run.test_appearance);
  if (progress && !progress(0.6, "rasterisation")) throw Error("dsm: cancelled");

  UtmFrame frame;
  frame.scale_m = manifest.frame.scale_m;
  frame.center_utm = manifest.frame.center_utm;
  const std::vector<Eigen::Vector3d> points =
      NadirAltitudeToPoints(render.altitude_m, nadir, frame);

  DsmProduct product;
  product.options = options;
  product.grid = options.bounds_m ? GridFromBounds((*options.bounds_m)[0],
                                                   (*options.bounds_m)[1],
                                                   (*options.bounds_m)[2],
                                                   (*options.bounds_m)[3],
                                                   options.cell_size_m)
                                  : GridForPoints(points, options.cell_size_m);
  FlattenResult flat = FlattenPoints(points, product.grid);
  if (flat.num_valid_cells == 0) {
    throw InputError(
        "dsm: no nadir point falls on the requested grid; expected --bounds inside "
        "the scene (UTM zone EPSG:" +
        std::to_string(manifest.frame.epsg) + ") (--bounds)");
  }
  product.run_dir = run.run_dir;
  product.scene_manifest_path = run.scene_manifest_path;
  product.epsg = manifest.frame.epsg;
  product.nadir_width = nadir.width;
  product.nadir_height = nadir.height;
  // Ground step of one column and one row (nadir: a column moves north by 2s/W, a row moves
  // east by 2s/H, METHOD §1.6).
  const Eigen::Matrix3d a_inverse = nadir.A.inverse();
  const Eigen::Vector3d column_step_m = frame.scale_m * a_inverse.col(0) * (2.0 / nadir.width);
  const Eigen::Vector3d row_step_m = frame.scale_m * a_inverse.col(1) * (2.0 / nadir.height);
  product.nadir_pixel_x_m = std::abs(column_step_m.x()) + std::abs(row_step_m.x());
  product.nadir_pixel_y_m = std::abs(column_step_m.y()) + std::abs(row_step_m.y());
  product.background_altitude_m = run.min_altitude_m;
  product.num_gaussians = static_cast<long>(run.model.size());
  product.training_iterations = run.options.iterations;
  product.num_points = static_cast<long>(points.size());
  product.num_points_used = flat.num_points_used;
  product.num_valid_cells = flat.num_valid_cells;
  product.created_utc = UtcNow();

  io::GeoRaster& r = product.raster;
  r.data = std::move(flat.height_m);
  r.geotransform = product.grid.Geotransform();
  r.has_geotransform = true;
  r.epsg = product.epsg;
  r.crs_wkt = io::CrsWktFromUserInput("EPSG:" + std::to_string(product.epsg), "frame.epsg");
  r.band_descriptions = {"height"};
  r.band_units = {"metre"};
  r.metadata["EOGS_HEIGHT_REFERENCE"] =
      "ellipsoidal height above the WGS 84 ellipsoid (EPSG:4979), metres";
  r.metadata["EOGS_DSM_METHOD"] = options.method;
  r.metadata["EOGS_DSM_CELL_SIZE_M"] = Num(options.cell_size_m);
  r.metadata["EOGS_VERSION"] = kVersion;
  r.metadata["EOGS_RUN_DIR"] = std::filesystem::absolute(run.run_dir).string();
  if (progress) progress(1.0, "done");
  return product;
}

std::string DsmProvenanceJson(const DsmProduct& p, const std::string& path) {
  Json j;
  j["schema_version"] = kRunMetadataSchemaVersion;
  j["product"] = "dsm";
  j["file"] = std::filesystem::path(path).filename().string();
  j["tool"] = {{"name", "eogs"}, {"version", kVersion}, {"git_sha", kGitSha}};
  j["created_utc"] = p.created_utc;
  j["run_dir"] = std::filesystem::absolute(p.run_dir).string();
  j["scene_manifest"] = p.scene_manifest_path;
  j["method"] = p.options.method;
  j["cell_size_m"] = p.options.cell_size_m;
  j["grid"] = {{"epsg", p.epsg},
               {"crs", "EPSG:" + std::to_string(p.epsg)},
               {"x_min_m", p.grid.x_min_m},
               {"y_max_m", p.grid.y_max_m},
               {"width", p.grid.width},
               {"height", p.grid.height},
               {"geotransform", p.grid.Geotransform()},
               {"origin", p.options.bounds_m ? "user_bounds" : "plyflatten"}};
  if (p.options.bounds_m) j["grid"]["bounds_m"] = *p.options.bounds_m;
  j["heights"] = {
      {"unit", "metre"}, {"reference", "WGS 84 ellipsoid (EPSG:4979)"}, {"nodata", "NaN"}};
  j["nadir_render"] = {{"width", p.nadir_width},
                       {"height", p.nadir_height},
                       {"pixel_x_m", p.nadir_pixel_x_m},
                       {"pixel_y_m", p.nadir_pixel_y_m},
                       {"background_altitude_m", p.background_altitude_m},
                       {"pixel_convention", "centres at (2i+1)/W-1"}};
  j["rasterisation"] = {{"rule", "plyflatten radius 1, sigma infinite: mean of 3x3 contributions"},
                        {"num_points", p.num_points},
                        {"num_points_used", p.num_points_used},
                        {"num_valid_cells", p.num_valid_cells}};
  j["model"] = {{"num_gaussians", p.num_gaussians}, {"training_iterations", p.training_iterations}};
  return j.dump(2) + "\n";
}

void WriteDsm(const DsmProduct& product,
              const std::string& path,
              const io::WriteGeoRasterOptions& raster_options) {
  io::WriteGeoRaster(path, product.raster, raster_options);
  util::WriteFileAtomically(path + ".json", DsmProvenanceJson(product, path));
}

}  // namespace eogs::dsm
