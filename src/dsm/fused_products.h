// Products of the TSDF fusion of a trained run (METHOD §8 with this project's fixes): every
// training view's altitude map (dsm/view_altitude_maps.h) fused into a sparse TSDF
// (fusion/tsdf_volume.h: 0.5 m voxels, 2 m truncation, cosine weights, priors) over the scene
// manifest's box (fusion::SceneVolumeBounds, voxel columns on the UTM lattice; the top raised to
// the highest rendered altitude, by at most one box height), then
//   - the TSDF DSM: the sub-voxel zero crossing per column (fusion/tsdf_dsm.h);
//   - the mesh: marching cubes at level 0, CGAL cleanup (degenerate faces, floaters,
//     non-manifold vertices, self-intersections, hole filling, optional simplification), in UTM
//     (easting, northing, ellipsoidal height), optionally coloured from the model's appearance;
//   - the mesh DSM: the highest mesh surface over each cell centre (mesh/dsm_from_mesh.h).
// The DSMs are made through dsm::MakeDsm (dsm_product.h, methods "tsdf" and "mesh"), on the
// nadir DSM's grid rules and GeoTIFF conventions.
#pragma once

#include "dsm/dsm_product.h"
#include "dsm/view_altitude_maps.h"
#include "fusion/tsdf_volume.h"
#include "mesh/mesh_cleanup.h"
#include "mesh/triangle_mesh.h"
#include "train/trained_run.h"
#include "util/progress.h"

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace eogs::dsm {

// A fused run: the volume and the maps it was fused from.
struct FusedRun {
  std::unique_ptr<fusion::TsdfVolume> volume;            // metric scene frame (metres about c)
  std::vector<ViewAltitudeMap> views;                    // as fused (colour kept when asked)
  Eigen::Vector3d center_utm = Eigen::Vector3d::Zero();  // c
  double scale_m = 1;                                    // s
  int epsg = 0;
  FusionRecord record;
};

// Renders the training views' altitude maps and fuses them. Throws InputError naming
// train_report.json when the run has no scene manifest, ConfigError for bad options.
// Progress: rendering (0–0.5), integration and priors (0.5–1).
FusedRun FuseRun(const train::TrainedRun& run,
                 const FusionOptions& options,
                 const util::ProgressFn& progress = util::NoProgress());

// Marching cubes of the fused volume in UTM, cleaned with `cleanup`; fills the mesh part of
// fused->record. Vertex colours (when `colour` and the views kept theirs): each vertex takes the
// colour of the training view that sees it most frontally (largest cosine between its normal
// and the view's ray) among the views whose altitude map does not occlude it (vertex altitude
// ≥ map altitude − one voxel), bilinear in that view's colour render.
mesh::GeoMesh ExtractCleanMesh(FusedRun* fused,
                               const mesh::MeshCleanupOptions& cleanup,
                               bool colour,
                               const util::ProgressFn& progress = util::NoProgress());

// Heights of a fused run on `grid` ([1, H, W] each). "tsdf": the column zero crossings
// (fusion::DsmFromTsdf) and their fused weight. "mesh": ExtractCleanMesh with `cleanup` (no
// colour), the highest mesh surface per cell centre (mesh::DsmFromMesh); confidence = the TSDF
// weight of the cell, 0 where only the mesh has a height (filled holes). NaN = no height.
struct FusedDsmRasters {
  util::ImageF height_m;
  util::ImageF confidence;
};
FusedDsmRasters SampleFusedDsm(FusedRun* fused,
                               const std::string& method,
                               const DsmGrid& grid,
                               const mesh::MeshCleanupOptions& cleanup);

struct MeshOptions {
  FusionOptions fusion;
  bool colour = true;  // vertex colour from the model's appearance
  void Check() const;  // throws ConfigError naming the option
};

struct MeshProduct {
  mesh::GeoMesh mesh;  // UTM, ellipsoidal heights, cleaned
  FusionRecord fusion;
  std::string run_dir;
  std::string scene_manifest_path;
  long num_gaussians = 0;
  int training_iterations = 0;
  std::string created_utc;
};

// `eogs mesh`: FuseRun, then ExtractCleanMesh. Progress: fusion (0–0.7), mesh (0.7–1).
MeshProduct MakeMesh(const train::TrainedRun& run,
                     const MeshOptions& options,
                     const util::ProgressFn& progress = util::NoProgress());

// "ply" or "glb" from the extension of `path` (case-insensitive); throws ConfigError naming -o
// otherwise.
std::string MeshFormatForPath(const std::string& path);

// The sidecar "<path>.json": mesh file, format, EPSG, the origin to add to the stored vertices
// (0 for PLY, whose vertices are UTM doubles; the glTF origin for .glb) and the axis mapping,
// provenance, the fusion parameters and the cleanup report.
std::string MeshProvenanceJson(const MeshProduct& product, const std::string& path);

// Writes the mesh (binary PLY with double UTM vertices, or glb relative to the origin) and its
// sidecar, each atomically. Throws ConfigError for another extension, IoError on write failure.
void WriteMesh(const MeshProduct& product, const std::string& path);

}  // namespace eogs::dsm
