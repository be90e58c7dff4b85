#include "dsm/dsm_product.h"

#include "dsm/fused_products.h"
#include "dsm/nadir_points.h"
#include "dsm/run_manifest.h"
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

void FusionOptions::Check() const {
  tsdf.Check();
  views.Check();
  cleanup.Check();
}

void DsmOptions::Check() const {
  if (method != "nadir" && method != "tsdf" && method != "mesh") {
    throw ConfigError("dsm: method '" + method +
                      "' is not available; expected nadir, tsdf or mesh (--method=" + method + ")");
  }
  if (!(cell_size_m > 0) || !std::isfinite(cell_size_m)) {
    throw ConfigError("dsm: cell size must be a positive number of metres (--cell-size=" +
                      Num(cell_size_m) + ")");
  }
  if (bounds_m) {
    const auto& b = *bounds_m;
    GridFromBounds(b[0], b[1], b[2], b[3], cell_size_m);  // throws on a bad extent
  }
  if (!(nadir_samples_per_cell >= 0) || !std::isfinite(nadir_samples_per_cell)) {
    throw ConfigError(
        "dsm: the nadir samples per cell must be a finite number >= 0 (--nadir-samples=" +
        Num(nadir_samples_per_cell) + ")");
  }
  if (method != "nadir") fusion.Check();
}

camera::AffineCamera NadirDsmCamera(const io::SceneManifest& manifest,
                                    double cell_size_m,
                                    double nadir_samples_per_cell) {
  camera::AffineCamera nadir = manifest.nadir;
  if (nadir_samples_per_cell <= 0) return nadir;
  // The raster spans the normalised square [-1, 1]^2, i.e. 2s metres along each axis.
  const double needed =
      std::ceil(2.0 * manifest.frame.scale_m * nadir_samples_per_cell / cell_size_m - 1e-9);
  constexpr double kMaxSide = 32768;  // a 1 G-pixel render is a mistake, not a request
  if (needed > kMaxSide) {
    throw ConfigError("dsm: the nadir render would need " + Num(needed) +
                      " pixels per side; expected fewer nadir samples per cell or a larger cell "
                      "(--nadir-samples=" +
                      Num(nadir_samples_per_cell) + ", --cell-size=" + Num(cell_size_m) + ")");
  }
  nadir.width = std::max(nadir.width, static_cast<int>(needed));
  nadir.height = std::max(nadir.height, static_cast<int>(needed));
  return nadir;
}

DsmGrid DefaultDsmGrid(const io::SceneManifest& manifest, double cell_size_m) {
  const camera::AffineCamera& nadir = manifest.nadir;
  UtmFrame frame;
  frame.scale_m = manifest.frame.scale_m;
  frame.center_utm = manifest.frame.center_utm;
  const util::ImageF ground(1, nadir.height, nadir.width, 0.0f);
  return GridForPoints(NadirAltitudeToPoints(ground, nadir, frame), cell_size_m);
}

std::string ConfidencePathFor(const std::string& path) {
  const std::filesystem::path p(path);
  return (p.parent_path() / (p.stem().string() + "_confidence" + p.extension().string())).string();
}

DsmProduct MakeDsm(const train::TrainedRun& run,
                   const DsmOptions& options,
                   const util::ProgressFn& progress) {
  options.Check();
  const io::SceneManifest& manifest = RunManifest(run, "dsm");
  if (manifest.nadir.width <= 0 || manifest.nadir.height <= 0) {
    throw InputError(
        "dsm: the scene manifest has no nadir camera raster; expected a positive "
        "size (nadir.width=" +
        std::to_string(manifest.nadir.width) + ") [" + run.scene_manifest_path + "]");
  }
  const camera::AffineCamera nadir =
      options.method == "nadir"
          ? NadirDsmCamera(manifest, options.cell_size_m, options.nadir_samples_per_cell)
          : manifest.nadir;
  DsmProduct product;
  product.options = options;
  UtmFrame frame;
  frame.scale_m = manifest.frame.scale_m;
  frame.center_utm = manifest.frame.center_utm;
  if (options.method == "nadir") {
    if (progress && !progress(0.0, "nadir render")) throw Error("dsm: cancelled");
    const train::AppearanceRender render =
        train::RenderWithAppearance(run, nadir, std::nullopt, run.test_appearance);
    if (progress && !progress(0.6, "rasterisation")) throw Error("dsm: cancelled");
    const std::vector<Eigen::Vector3d> points =
        NadirAltitudeToPoints(render.altitude_m, nadir, frame);
    product.grid = options.bounds_m ? GridFromBounds((*options.bounds_m)[0],
                                                     (*options.bounds_m)[1],
                                                     (*options.bounds_m)[2],
                                                     (*options.bounds_m)[3],
                                                     options.cell_size_m)
                                    : DefaultDsmGrid(manifest, options.cell_size_m);
    FlattenResult flat = FlattenPoints(points, product.grid);
    product.num_points = static_cast<long>(points.size());
    product.num_points_used = flat.num_points_used;
    product.num_valid_cells = flat.num_valid_cells;
    product.raster.data = std::move(flat.height_m);
  } else {
    product.grid = options.bounds_m ? GridFromBounds((*options.bounds_m)[0],
                                                     (*options.bounds_m)[1],
                                                     (*options.bounds_m)[2],
                                                     (*options.bounds_m)[3],
                                                     options.cell_size_m)
                                    : DefaultDsmGrid(manifest, options.cell_size_m);
    FusionOptions fusion_options = options.fusion;
    fusion_options.views.keep_colour = false;
    FusedRun fused = FuseRun(run, fusion_options, util::SubProgress(progress, 0.0, 0.8));
    if (progress && !progress(0.8, "sampling")) throw Error("dsm: cancelled");
    FusedDsmRasters rasters =
        SampleFusedDsm(&fused, options.method, product.grid, fusion_options.cleanup);
    product.raster.data = std::move(rasters.height_m);
    product.confidence = io::GeoRaster{};
    product.confidence->data = std::move(rasters.confidence);
    product.fusion = std::move(fused.record);
    for (float v : product.raster.data.data()) product.num_valid_cells += std::isfinite(v);
  }
  if (product.num_valid_cells == 0) {
    throw InputError("dsm: no " + options.method +
                     " height falls on the requested grid; expected --bounds inside "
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
  product.created_utc = UtcNow();

  io::GeoRaster& r = product.raster;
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
  if (product.confidence) {
    io::GeoRaster& c = *product.confidence;
    c.geotransform = r.geotransform;
    c.has_geotransform = true;
    c.epsg = r.epsg;
    c.crs_wkt = r.crs_wkt;
    c.band_descriptions = {"confidence"};
    c.band_units = {""};
    c.metadata = r.metadata;
    c.metadata.erase("EOGS_HEIGHT_REFERENCE");
    c.metadata["EOGS_CONFIDENCE"] =
        "fused TSDF weight of the surface voxel: sum over views of the cosine between the "
        "surface normal and the viewing ray (0 = filled, not observed)";
  }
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
  if (p.confidence) {
    j["confidence"] = {{"file", std::filesystem::path(ConfidencePathFor(path)).filename().string()},
                       {"band",
                        "fused TSDF weight per cell (sum of cosine weights over views; "
                        "0 = hole-filled mesh, NaN = no height)"}};
  }
  if (p.fusion) {
    j["fusion"] = Json::parse(FusionRecordJson(*p.fusion));
    j["model"] = {{"num_gaussians", p.num_gaussians},
                  {"training_iterations", p.training_iterations}};
    return j.dump(2) + "\n";
  }
  j["nadir_render"] = {{"width", p.nadir_width},
                       {"height", p.nadir_height},
                       {"pixel_x_m", p.nadir_pixel_x_m},
                       {"pixel_y_m", p.nadir_pixel_y_m},
                       {"samples_per_cell", p.options.nadir_samples_per_cell},
                       {"background_altitude_m", p.background_altitude_m},
                       {"pixel_convention", "centres at (2i+1)/W-1"}};
  j["rasterisation"] = {{"rule", "plyflatten radius 1, sigma infinite: mean of 3x3 contributions"},
                        {"num_points", p.num_points},
                        {"num_points_used", p.num_points_used},
                        {"num_valid_cells", p.num_valid_cells}};
  j["model"] = {{"num_gaussians", p.num_gaussians}, {"training_iterations", p.training_iterations}};
  return j.dump(2) + "\n";
}

std::string FusionRecordJson(const FusionRecord& f) {
  Json views = Json::array();
  for (const FusionRecord::View& v : f.views) {
    views.push_back({{"name", v.name},
                     {"width", v.width},
                     {"height", v.height},
                     {"shift_px", {v.shift.du_px, v.shift.dv_px}}});
  }
  Json j = {{"voxel_m", f.tsdf.voxel_m},
            {"truncation_m", f.tsdf.truncation_m()},
            {"priors", f.tsdf.apply_priors},
            {"max_altitude_jump_m", f.tsdf.max_altitude_jump_m},
            {"weights", "cosine of edge-aware normal and viewing ray (METHOD 8.3)"},
            {"shift_mode", f.shift_mode},
            {"shift_convention", "observation(p) = render(p + shift), pixels (column, row)"},
            {"views", views},
            {"volume",
             {{"voxels", f.volume_voxels},
              {"min_m", f.volume_min_m},
              {"blocks", f.num_blocks},
              {"bytes", f.volume_bytes}}},
            {"seconds", {{"render", f.seconds_render}, {"integrate", f.seconds_integrate}}}};
  if (f.has_mesh) {
    const mesh::MeshCleanupReport& c = f.cleanup;
    const mesh::MeshCleanupOptions& o = f.cleanup_options;
    j["seconds"]["marching_cubes"] = f.seconds_marching_cubes;
    j["seconds"]["cleanup"] = f.seconds_cleanup;
    j["mesh"] = {{"raw_vertices", f.raw_vertices},
                 {"raw_faces", f.raw_faces},
                 {"coloured", f.coloured},
                 {"cleanup_options",
                  {{"min_component_faces", o.min_component_faces},
                   {"max_hole_edges", o.max_hole_edges},
                   {"max_hole_area_m2", o.max_hole_area_m2},
                   {"fair_holes", o.fair_holes},
                   {"simplify_edge_ratio", o.simplify_edge_ratio}}},
                 {"cleanup",
                  {{"input_faces", c.input_faces},
                   {"degenerate_faces_removed", c.degenerate_faces_removed},
                   {"components_before", c.components_before},
                   {"components_removed", c.components_removed},
                   {"non_manifold_vertices_duplicated", c.non_manifold_vertices_duplicated},
                   {"self_intersecting_before", c.self_intersecting_before},
                   {"self_intersecting_after", c.self_intersecting_after},
                   {"holes_before",
                    {{"count", c.holes_before.count},
                     {"area_m2", c.holes_before.area_m2},
                     {"fillable", c.holes_before.fillable}}},
                   {"holes_after",
                    {{"count", c.holes_after.count},
                     {"area_m2", c.holes_after.area_m2},
                     {"fillable", c.holes_after.fillable}}},
                   {"holes_filled", c.holes_filled},
                   {"hole_fill_failures", c.hole_fill_failures},
                   {"output_faces", c.output_faces},
                   {"output_vertices", c.output_vertices}}}};
  }
  return j.dump();
}

void WriteDsm(const DsmProduct& product,
              const std::string& path,
              const io::WriteGeoRasterOptions& raster_options) {
  io::WriteGeoRaster(path, product.raster, raster_options);
  if (product.confidence) {
    io::WriteGeoRaster(ConfidencePathFor(path), *product.confidence, raster_options);
  }
  util::WriteFileAtomically(path + ".json", DsmProvenanceJson(product, path));
}

}  // namespace eogs::dsm
