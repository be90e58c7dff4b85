// `eogs dsm`: the DSM of a trained run. Method "nadir" (METHOD §7.1): render the scene
// manifest's nadir camera (§1.6: A = [[0, 1, 0], [1, 0, 0], [0, 0, s]], b = 0, the raster size of
// the first view, export background altitude = the run's min altitude), unproject every pixel to
// UTM (dsm/nadir_points.h), rasterise with the plyflatten rule (dsm/flatten.h) on the grid the
// points give or on a user grid, and write a Float32 COG GeoTIFF (EPSG of the scene's UTM zone,
// NaN nodata, heights in metres above the WGS 84 ellipsoid) with a JSON provenance sidecar
// `<output>.json` (schemas/run_metadata.schema.json). Methods "tsdf" and "mesh" (METHOD §8,
// dsm/fused_products.h): the TSDF fusion of the training views' altitude maps, sampled at the
// cell centres as the sub-voxel zero crossing per column ("tsdf") or as the highest surface of
// the cleaned marching-cubes mesh ("mesh"), on the same grid as "nadir" (the plyflatten grid of
// the nadir camera's pixel centres, or the user grid) and with the same GeoTIFF conventions,
// plus a companion confidence raster (fused TSDF weight per cell) named in the sidecar.
#pragma once

#include "camera/affine_camera.h"
#include "dsm/flatten.h"
#include "dsm/view_altitude_maps.h"
#include "fusion/tsdf_volume.h"
#include "io/raster_io.h"
#include "mesh/mesh_cleanup.h"
#include "train/trained_run.h"
#include "util/progress.h"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace eogs::dsm {

inline constexpr const char* kRunMetadataSchemaVersion = "1.1";

// Options of the TSDF fusion (methods "tsdf" and "mesh", and `eogs mesh`).
struct FusionOptions {
  fusion::TsdfOptions tsdf;          // METHOD §8.2–8.5 defaults
  ViewAltitudeOptions views;         // per-view shifts (default zero)
  mesh::MeshCleanupOptions cleanup;  // used where a mesh is made

  void Check() const;  // throws ConfigError naming the option
};

// What a fused product records about its fusion (sidecars, reports).
struct FusionRecord {
  fusion::TsdfOptions tsdf;
  std::string shift_mode;  // "warp_altitude" or "camera_offset"
  struct View {
    std::string name;
    int width = 0;
    int height = 0;
    PixelShift shift;
  };
  std::vector<View> views;
  std::array<int, 3> volume_voxels{0, 0, 0};    // per axis
  std::array<double, 3> volume_min_m{0, 0, 0};  // metric frame (metres about c)
  long num_blocks = 0;
  long volume_bytes = 0;
  double seconds_render = 0;
  double seconds_integrate = 0;  // allocation, integration and priors
  // Mesh (when one was made):
  bool has_mesh = false;
  long raw_vertices = 0;
  long raw_faces = 0;
  double seconds_marching_cubes = 0;
  double seconds_cleanup = 0;
  mesh::MeshCleanupOptions cleanup_options;
  mesh::MeshCleanupReport cleanup;
  bool coloured = false;
};

struct DsmOptions {
  std::string method = "nadir";  // "nadir", "tsdf" or "mesh"
  double cell_size_m = 0.5;      // r, metres (the reference: 0.5 for JAX, 0.3 for IARPA)
  // User grid (UTM metres of the scene's zone, gdalwarp -te order: x_min y_min x_max y_max);
  // unset: the plyflatten grid of all points.
  std::optional<std::array<double, 4>> bounds_m;
  // Method "nadir": the render's raster is refined until each axis has at least this many
  // pixels per DSM cell (a ground pixel <= cell / samples), never coarser than the manifest's
  // raster. 0 = the manifest's raster as is (the reference, METHOD §7.1: the first image's size
  // over 2s x 2s, 0.56 x 0.61 m on JAX_068 but 1.9 m on a 1 m GSD scene, where a third of the
  // 0.5 m cells then receive no point). 2 by measurement: JAX_068 rgb nadir MAE 1.409 (0) ->
  // 1.413 (1) -> 1.361 m (2) -> 1.354 (3); the synthetic quickstart scene 2.34 -> 2.04 m.
  double nadir_samples_per_cell = 2.0;
  FusionOptions fusion;  // methods "tsdf" and "mesh"

  void Check() const;  // throws ConfigError naming the option
};

struct DsmProduct {
  io::GeoRaster raster;  // [1, H, W] heights, georeferenced, band "height", metadata set
  DsmGrid grid;
  DsmOptions options;
  std::string run_dir;
  std::string scene_manifest_path;
  int epsg = 0;
  int nadir_width = 0;  // nadir render raster, pixels
  int nadir_height = 0;
  double nadir_pixel_x_m = 0;  // ground size of a nadir pixel along easting / northing
  double nadir_pixel_y_m = 0;
  double background_altitude_m = 0;
  long num_gaussians = 0;
  int training_iterations = 0;
  long num_points = 0;       // nadir pixels unprojected
  long num_points_used = 0;  // of which reached the grid
  long num_valid_cells = 0;
  std::string created_utc;  // ISO 8601
  // Methods "tsdf" and "mesh": fused weight per cell ([1, H, W], the raster's grid; NaN where the
  // DSM is NaN, 0 where only the hole-filled mesh gives a height) and the fusion's record.
  std::optional<io::GeoRaster> confidence;
  std::optional<FusionRecord> fusion;
};

// The camera of the nadir DSM: manifest.nadir with its raster refined as
// DsmOptions::nadir_samples_per_cell says (the mapping A, b is unchanged, the grid of normalised
// pixel centres only gets denser).
camera::AffineCamera NadirDsmCamera(const io::SceneManifest& manifest,
                                    double cell_size_m,
                                    double nadir_samples_per_cell);

// Builds the DSM of `run` with options.method. Needs the run's scene manifest (for the nadir
// camera, the frame and the UTM zone): throws InputError naming train_report.json when it is not
// recorded or missing. Progress: render, then rasterisation (nadir); fusion, then sampling.
DsmProduct MakeDsm(const train::TrainedRun& run,
                   const DsmOptions& options,
                   const util::ProgressFn& progress = util::NoProgress());

// The provenance document (schemas/run_metadata.schema.json) of a product written to `path`.
std::string DsmProvenanceJson(const DsmProduct& product, const std::string& path);

// The grid every method uses without user bounds: the plyflatten grid (METHOD §7.1) of the nadir
// camera's pixel centres (which do not depend on the altitude for the vertical nadir camera).
DsmGrid DefaultDsmGrid(const io::SceneManifest& manifest, double cell_size_m);

// The companion confidence raster of a DSM written to `path`: "<stem>_confidence<ext>" beside it.
std::string ConfidencePathFor(const std::string& path);

// Writes the GeoTIFF (COG layout unless `raster_options` says otherwise) at `path`, the
// confidence raster (when the product has one) at ConfidencePathFor(path), and the sidecar at
// `path` + ".json", each atomically. Throws IoError when a file cannot be written.
void WriteDsm(const DsmProduct& product,
              const std::string& path,
              const io::WriteGeoRasterOptions& raster_options = {});

// JSON of a fusion record (the "fusion" object of the DSM and mesh sidecars).
std::string FusionRecordJson(const FusionRecord& record);

}  // namespace eogs::dsm
