#include "dsm/fused_products.h"

#include "camera/pixel_convention.h"
#include "fusion/tsdf_dsm.h"
#include "mesh/dsm_from_mesh.h"
#include "mesh/gltf_io.h"
#include "mesh/ply_io.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/parallel.h"
#include "util/version.h"

#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace eogs::dsm {
namespace {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string UtcNow() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

io::RasterGrid ToRasterGrid(const DsmGrid& grid, int epsg) {
  io::RasterGrid g;
  g.width = grid.width;
  g.height = grid.height;
  g.geotransform = grid.Geotransform();
  g.crs_wkt = io::CrsWktFromUserInput("EPSG:" + std::to_string(epsg), "frame.epsg");
  return g;
}

// Bilinear sample of channel c at pixel position (px, py) (pixel centres on integers), clamped.
float SampleBilinear(const util::ImageF& image, int c, double px, double py) {
  const int w = image.width(), h = image.height();
  px = std::clamp(px, 0.0, w - 1.0);
  py = std::clamp(py, 0.0, h - 1.0);
  const int x0 = std::min(static_cast<int>(px), w - 1), y0 = std::min(static_cast<int>(py), h - 1);
  const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
  const double fx = px - x0, fy = py - y0;
  return static_cast<float>((1 - fy) * ((1 - fx) * image.at(c, y0, x0) + fx * image.at(c, y0, x1)) +
                            fy * ((1 - fx) * image.at(c, y1, x0) + fx * image.at(c, y1, x1)));
}

// Vertex colours from the views' colour renders (see ExtractCleanMesh).
void ColourVertices(const FusedRun& fused, mesh::TriangleMesh* m) {
  const std::vector<Eigen::Vector3d> normals = mesh::VertexNormals(*m);
  struct ViewGeometry {
    const ViewAltitudeMap* map;
    Eigen::Vector3d up_ray;  // unit world direction up the viewing ray (metric frame)
  };
  std::vector<ViewGeometry> views;
  for (const ViewAltitudeMap& v : fused.views) {
    if (v.colour.empty()) continue;
    const Eigen::Vector3d d = v.view.camera.A.inverse() * Eigen::Vector3d::UnitZ();
    views.push_back({&v, d.normalized()});
  }
  if (views.empty()) return;
  const double tolerance_m = fused.volume->voxel_m();
  m->colors.assign(m->vertices.size(), Eigen::Vector3f(0.5f, 0.5f, 0.5f));
  util::ParallelFor(m->vertices.size(), 1024, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const Eigen::Vector3d x_world = (m->vertices[i] - fused.center_utm) / fused.scale_m;
      double best_score = -2;
      bool best_visible = false;
      Eigen::Vector3f best(0.5f, 0.5f, 0.5f);
      for (const ViewGeometry& g : views) {
        const camera::AffineCamera& cam = g.map->view.camera;
        const Eigen::Vector3d uva = cam.Project(x_world);
        if (!(std::abs(uva.x()) <= 1 && std::abs(uva.y()) <= 1)) continue;
        const double px = camera::PixelFromNormalized(uva.x(), cam.width);
        const double py = camera::PixelFromNormalized(uva.y(), cam.height);
        const float a_map = SampleBilinear(g.map->view.altitude_m, 0, px, py);
        const bool visible = std::isfinite(a_map) && uva.z() >= a_map - tolerance_m;
        const double score = normals[i].dot(g.up_ray);
        if ((visible && !best_visible) || (visible == best_visible && score > best_score)) {
          best_visible = visible;
          best_score = score;
          const util::ImageF& colour = g.map->colour;
          for (int c = 0; c < 3; ++c) {
            const int channel = std::min(c, colour.channels() - 1);
            best[c] = std::clamp(SampleBilinear(colour, channel, px, py), 0.0f, 1.0f);
          }
        }
      }
      m->colors[i] = best;
    }
  });
}

// The volume's top, metres: the box's top, raised to the highest altitude the views render (the
// largest per-view 99.9th percentile of the finite altitudes, so that a few floater pixels do not
// count) plus the truncation band, by at most one box height. The Gaussians move freely in
// training and build roofs above the height range that prepare estimated from tie points (on
// `eogs synth`'s 128 m scene, seed 3, a 40 m tower rose 8 m above it); a volume cut under such a
// roof fuses no surface there and the DSM falls through to the ground.
double VolumeTop(const std::vector<ViewAltitudeMap>& views,
                 const fusion::VolumeBounds& bounds,
                 double truncation_m) {
  double highest = -std::numeric_limits<double>::infinity();
  std::vector<float> finite;
  for (const ViewAltitudeMap& v : views) {
    finite.clear();
    for (const float a : v.view.altitude_m.data()) {
      if (std::isfinite(a)) finite.push_back(a);
    }
    if (finite.empty()) continue;
    const auto k = static_cast<std::ptrdiff_t>(0.999 * static_cast<double>(finite.size() - 1));
    std::nth_element(finite.begin(), finite.begin() + k, finite.end());
    highest = std::max(highest, static_cast<double>(finite[k]));
  }
  const double box_top = bounds.max_m.z();
  const double box_height = bounds.max_m.z() - bounds.min_m.z();
  return std::clamp(highest + truncation_m, box_top, box_top + box_height);
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

}  // namespace

FusedRun FuseRun(const train::TrainedRun& run,
                 const FusionOptions& options,
                 const util::ProgressFn& progress) {
  options.Check();
  const auto start = Clock::now();
  FusedRun fused;
  fused.views = RenderViewAltitudeMaps(run, options.views, util::SubProgress(progress, 0.0, 0.5));
  const io::SceneManifest& manifest = *run.manifest;  // checked by RenderViewAltitudeMaps
  fused.center_utm = manifest.frame.center_utm;
  fused.scale_m = manifest.frame.scale_m;
  fused.epsg = manifest.frame.epsg;
  FusionRecord& record = fused.record;
  record.tsdf = options.tsdf;
  record.shift_mode =
      options.views.shift_mode == ShiftMode::kWarpAltitude ? "warp_altitude" : "camera_offset";
  for (const ViewAltitudeMap& v : fused.views) {
    record.views.push_back({v.view_name, v.view.camera.width, v.view.camera.height, v.shift});
  }
  record.seconds_render = SecondsSince(start);
  if (progress && !progress(0.5, "integration")) throw Error("dsm: cancelled");

  const auto integrate_start = Clock::now();
  fusion::VolumeBounds bounds = fusion::SceneVolumeBounds(manifest.frame.min_world,
                                                          manifest.frame.max_world,
                                                          fused.scale_m,
                                                          fused.center_utm,
                                                          options.tsdf.voxel_m);
  bounds.max_m.z() = VolumeTop(fused.views, bounds, options.tsdf.truncation_m());
  fused.volume = std::make_unique<fusion::TsdfVolume>(options.tsdf, bounds, fused.scale_m);
  std::vector<fusion::AltitudeView> views;
  views.reserve(fused.views.size());
  for (const ViewAltitudeMap& v : fused.views) views.push_back(v.view);
  fused.volume->Integrate(views);
  record.seconds_integrate = SecondsSince(integrate_start);
  const Eigen::Vector3i dims = fused.volume->dims();
  record.volume_voxels = {dims.x(), dims.y(), dims.z()};
  const Eigen::Vector3d& origin = fused.volume->origin_m();
  record.volume_min_m = {origin.x(), origin.y(), origin.z()};
  record.num_blocks = static_cast<long>(fused.volume->num_blocks());
  record.volume_bytes = static_cast<long>(fused.volume->MemoryBytes());
  if (progress) progress(1.0, "fused");
  return fused;
}

mesh::GeoMesh ExtractCleanMesh(FusedRun* fused,
                               const mesh::MeshCleanupOptions& cleanup,
                               bool colour,
                               const util::ProgressFn& progress) {
  EOGS_CHECK(fused != nullptr && fused->volume != nullptr);
  cleanup.Check();
  FusionRecord& record = fused->record;
  if (progress && !progress(0.0, "marching cubes")) throw Error("dsm: cancelled");
  auto start = Clock::now();
  mesh::GeoMesh geo;
  geo.epsg = fused->epsg;
  geo.mesh = fused->volume->ExtractMesh();
  // Metric frame -> UTM: the metric z is already the ellipsoidal height (c has no height).
  for (Eigen::Vector3d& v : geo.mesh.vertices) v += fused->center_utm;
  record.has_mesh = true;
  record.raw_vertices = geo.mesh.num_vertices();
  record.raw_faces = geo.mesh.num_faces();
  record.seconds_marching_cubes = SecondsSince(start);
  if (progress && !progress(0.3, "cleanup")) throw Error("dsm: cancelled");
  start = Clock::now();
  record.cleanup_options = cleanup;
  record.cleanup = mesh::CleanMesh(geo.mesh, cleanup);
  record.seconds_cleanup = SecondsSince(start);
  if (colour) {
    if (progress && !progress(0.9, "colour")) throw Error("dsm: cancelled");
    ColourVertices(*fused, &geo.mesh);
  }
  record.coloured = !geo.mesh.colors.empty();
  if (progress) progress(1.0, "mesh");
  return geo;
}

FusedDsmRasters SampleFusedDsm(FusedRun* fused,
                               const std::string& method,
                               const DsmGrid& grid,
                               const mesh::MeshCleanupOptions& cleanup) {
  EOGS_CHECK(fused != nullptr && fused->volume != nullptr);
  const io::RasterGrid raster_grid = ToRasterGrid(grid, fused->epsg);
  fusion::TsdfDsm tsdf =
      fusion::DsmFromTsdf(*fused->volume, fused->center_utm, fused->epsg, raster_grid);
  FusedDsmRasters out;
  if (method == "tsdf") {
    out.height_m = std::move(tsdf.dsm.data);
    out.confidence = std::move(tsdf.confidence.data);
    return out;
  }
  if (method != "mesh") {
    throw ConfigError("dsm: method '" + method + "' is not a fused method; expected tsdf or mesh");
  }
  const mesh::GeoMesh geo = ExtractCleanMesh(fused, cleanup, false);
  out.height_m = std::move(mesh::DsmFromMesh(geo, raster_grid).data);
  out.confidence = std::move(tsdf.confidence.data);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t k = 0; k < out.height_m.data().size(); ++k) {
    float& c = out.confidence.data()[k];
    if (!std::isfinite(out.height_m.data()[k])) {
      c = nan;
    } else if (!std::isfinite(c)) {
      c = 0.0f;
    }
  }
  return out;
}

void MeshOptions::Check() const { fusion.Check(); }

MeshProduct MakeMesh(const train::TrainedRun& run,
                     const MeshOptions& options,
                     const util::ProgressFn& progress) {
  options.Check();
  FusionOptions fusion_options = options.fusion;
  fusion_options.views.keep_colour = options.colour;
  FusedRun fused = FuseRun(run, fusion_options, util::SubProgress(progress, 0.0, 0.7));
  MeshProduct product;
  product.mesh = ExtractCleanMesh(
      &fused, fusion_options.cleanup, options.colour, util::SubProgress(progress, 0.7, 1.0));
  if (product.mesh.mesh.num_faces() == 0) {
    throw InputError(
        "mesh: the fused surface has no face left after cleanup; expected a trained run whose "
        "views see a surface inside the scene box (--min-component-faces=" +
        std::to_string(fusion_options.cleanup.min_component_faces) + ") [" + run.run_dir + "]");
  }
  product.fusion = std::move(fused.record);
  product.run_dir = run.run_dir;
  product.scene_manifest_path = run.scene_manifest_path;
  product.num_gaussians = static_cast<long>(run.model.size());
  product.training_iterations = run.options.iterations;
  product.created_utc = UtcNow();
  return product;
}

std::string MeshFormatForPath(const std::string& path) {
  const std::string ext = Lower(std::filesystem::path(path).extension().string());
  if (ext == ".ply") return "ply";
  if (ext == ".glb") return "glb";
  throw ConfigError("mesh: unknown mesh format '" + ext +
                    "'; expected a .ply or .glb output (-o=" + path + ")");
}

std::string MeshProvenanceJson(const MeshProduct& p, const std::string& path) {
  const std::string format = MeshFormatForPath(path);
  Json j;
  j["schema_version"] = kRunMetadataSchemaVersion;
  j["product"] = "mesh";
  j["mesh"] = std::filesystem::path(path).filename().string();
  j["format"] = format;
  j["tool"] = {{"name", "eogs"}, {"version", kVersion}, {"git_sha", kGitSha}};
  j["created_utc"] = p.created_utc;
  j["run_dir"] = std::filesystem::absolute(p.run_dir).string();
  j["scene_manifest"] = p.scene_manifest_path;
  j["epsg"] = p.mesh.epsg;
  j["crs"] = "EPSG:" + std::to_string(p.mesh.epsg);
  j["units"] = "metre";
  j["height_reference"] = "WGS 84 ellipsoid";
  if (format == "ply") {
    j["origin_utm"] = {0.0, 0.0, 0.0};
    j["axes"] = "x=east,y=north,z=up";
    j["vertex_precision"] = "double";
  } else {
    const Eigen::Vector3d origin = mesh::GltfOrigin(p.mesh.mesh);
    j["origin_utm"] = {origin.x(), origin.y(), origin.z()};
    j["axes"] = mesh::kGltfAxes;
    j["vertex_precision"] = "float";
  }
  j["vertices"] = p.mesh.mesh.num_vertices();
  j["faces"] = p.mesh.mesh.num_faces();
  j["surface_area_m2"] = mesh::SurfaceArea(p.mesh.mesh);
  j["fusion"] = Json::parse(FusionRecordJson(p.fusion));
  j["model"] = {{"num_gaussians", p.num_gaussians}, {"training_iterations", p.training_iterations}};
  return j.dump(2) + "\n";
}

void WriteMesh(const MeshProduct& product, const std::string& path) {
  const std::string format = MeshFormatForPath(path);
  const std::string sidecar = MeshProvenanceJson(product, path);
  if (format == "ply") {
    mesh::WritePly(path, product.mesh);
  } else {
    mesh::WriteGlb(path, product.mesh);  // also writes a minimal "<path>.json", replaced below
  }
  util::WriteFileAtomically(path + ".json", sidecar);
}

}  // namespace eogs::dsm
