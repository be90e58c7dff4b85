// `eogs dsm`: the DSM of a trained run (METHOD §7.1, method "nadir"): render the scene
// manifest's nadir camera (§1.6: A = [[0, 1, 0], [1, 0, 0], [0, 0, s]], b = 0, the raster size of
// the first view, export background altitude = the run's min altitude), unproject every pixel to
// UTM (dsm/nadir_points.h), rasterise with the plyflatten rule (dsm/flatten.h) on the grid the
// points give or on a user grid, and write a Float32 COG GeoTIFF (EPSG of the scene's UTM zone,
// NaN nodata, heights in metres above the WGS 84 ellipsoid) with a JSON provenance sidecar
// `<output>.json` (schemas/run_metadata.schema.json).
#pragma once

#include "dsm/flatten.h"
#include "io/raster_io.h"
#include "train/trained_run.h"
#include "util/progress.h"

#include <array>
#include <optional>
#include <string>

namespace eogs::dsm {

inline constexpr const char* kRunMetadataSchemaVersion = "1.0";

struct DsmOptions {
  std::string method = "nadir";  // the only method so far
  double cell_size_m = 0.5;      // r, metres (the reference: 0.5 for JAX, 0.3 for IARPA)
  // User grid (UTM metres of the scene's zone, gdalwarp -te order: x_min y_min x_max y_max);
  // unset: the plyflatten grid of all points.
  std::optional<std::array<double, 4>> bounds_m;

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
};

// Builds the DSM of `run`. Needs the run's scene manifest (for the nadir camera, the frame and
// the UTM zone): throws InputError naming train_report.json when it is not recorded or missing.
// Progress: render, then rasterisation.
DsmProduct MakeDsm(const train::TrainedRun& run,
                   const DsmOptions& options,
                   const util::ProgressFn& progress = util::NoProgress());

// The provenance document (schemas/run_metadata.schema.json) of a product written to `path`.
std::string DsmProvenanceJson(const DsmProduct& product, const std::string& path);

// Writes the GeoTIFF (COG layout unless `raster_options` says otherwise) at `path` and the
// sidecar at `path` + ".json", each atomically. Throws IoError when a file cannot be written.
void WriteDsm(const DsmProduct& product,
              const std::string& path,
              const io::WriteGeoRasterOptions& raster_options = {});

}  // namespace eogs::dsm
