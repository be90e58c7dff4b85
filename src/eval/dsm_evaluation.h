// Accuracy of a DSM against a truth DSM (LiDAR) with the DFC2019/EOGS protocol (DESIGN.md §6,
// METHOD.md §7.2-7.3): the prediction is resampled onto the truth grid, truth pixels of excluded
// classes (water) and of a keep/drop mask are set to NaN, then registration (registration.h),
// clipping to [min(truth) − m, max(truth) + m] and the error statistics (dsm_metrics.h).
// Masks act on the truth BEFORE registration, so a masked and an unmasked score each have their
// own shift and offset. Heights in metres; errors are prediction − truth.
#pragma once

#include "eval/dsm_metrics.h"
#include "eval/registration.h"
#include "io/raster_io.h"
#include "util/image.h"
#include "util/progress.h"

#include <array>
#include <string>
#include <vector>

namespace eogs::eval {

struct EvalOptions {
  bool register_dsm = true;         // false: no shift and no vertical offset (clipping stays)
  ShiftSearchOptions shift_search;  // horizontal search (radius 5 px per level, pyramid > 100 px)
  double clip_margin_m = 10.0;      // metres beyond the truth's range clipped, >= 0
  std::vector<int> water_classes = {9};  // classification codes excluded (ASPRS 9 = water)
  io::Resampling resampling = io::Resampling::kBilinear;  // prediction -> truth grid
  void Check() const;                                     // throws ConfigError naming the field
};

// Files of one evaluation. Empty strings mean "not given".
struct EvalInputs {
  std::string prediction_path;      // DSM to score (any GDAL raster with georeferencing)
  std::string truth_path;           // truth DSM
  std::string truth_georef_path;    // DFC2019 sidecar; "" = the raster's, else <truth stem>.txt
  std::string truth_crs;            // CRS of the truth ("EPSG:32617"); "" = the raster's
  std::string classification_path;  // classification on the truth grid (water_classes excluded)
  std::string mask_path;            // keep/drop mask on the truth grid: 0 = excluded, else kept
};

// The DFC2019 `<aoi>_DSM.txt` sidecar: four numbers.
struct Dfc2019Georef {
  double easting_m = 0.0;   // x of the LOWER-left corner of the grid
  double northing_m = 0.0;  // y of the lower-left corner
  int size_px = 0;          // width = height
  double resolution_m = 0.0;
  // North-up geotransform (GDAL order) of the size_px × size_px grid.
  std::array<double, 6> Geotransform() const;
};

// Parses a sidecar; throws InputError naming the file and the bad value.
Dfc2019Georef ReadDfc2019Georef(const std::string& path);

struct RegistrationResult {
  bool enabled = true;
  PixelShift shift;           // see registration.h for the convention
  double shift_east_m = 0.0;  // the shift as a displacement in the truth CRS
  double shift_north_m = 0.0;
  double vertical_offset_m = 0.0;  // added to the prediction: mean(truth) − mean(prediction)
  double ncc = 0.0;                // correlation at the shift (NaN when undefined, e.g. flat)
  int pyramid_levels = 0;
};

struct PixelCounts {
  long grid = 0;                 // truth cells (H × W)
  long truth_valid = 0;          // finite truth cells before any exclusion
  long excluded_by_classes = 0;  // finite truth cells of an excluded class
  long excluded_by_mask = 0;     // finite truth cells dropped by the mask (and not by classes)
  long evaluated = 0;            // finite truth cells kept
  long prediction_valid = 0;     // evaluated cells with a finite prediction (before registration)
  long scored = 0;               // evaluated cells with a finite registered prediction
};

struct DsmScore {
  std::string name;  // "without_mask" (classes only) or "with_mask" (classes and mask)
  bool classes_applied = false;
  bool mask_applied = false;
  PixelCounts pixels;
  double completeness = 0.0;  // prediction_valid / evaluated
  RegistrationResult registration;
  ErrorStatistics errors;
  util::ImageF registered;  // [1, H, W] registered, clipped prediction on the truth grid
  util::ImageF error;       // [1, H, W] registered − truth, NaN where not scored
};

// Scores `prediction` (already on the truth grid, [1, H, W]) against `truth` ([1, H, W], excluded
// cells NaN). Fills pixels.evaluated/prediction_valid/scored, completeness, registration (shift in
// pixels only), errors and the two rasters. Throws InputError when no truth cell is left or no
// evaluated cell has a prediction.
DsmScore ScoreOnTruthGrid(const util::ImageF& truth,
                          const util::ImageF& prediction,
                          const EvalOptions& options);

struct EvalReport {
  EvalInputs inputs;
  EvalOptions options;
  std::string truth_georef_source;  // "raster" or "sidecar"
  std::string truth_georef_path;    // the sidecar used, "" for "raster"
  io::RasterGrid truth_grid;        // the grid every output lies on
  int prediction_width = 0;
  int prediction_height = 0;
  std::string prediction_crs_wkt;     // "" when the file has none (then taken as the truth's)
  bool prediction_resampled = false;  // false when copied cell for cell (aligned grids)
  std::vector<std::string> notes;     // facts worth telling the user (non-fatal)
  std::vector<DsmScore> scores;       // without_mask, then with_mask when a mask was given
  const DsmScore& headline() const { return scores.back(); }
};

// Runs the whole protocol on files. Throws InputError (bad or inconsistent inputs: missing
// georeferencing, non-overlapping extents, coordinates in degrees, mask of the wrong size, an
// all-NaN prediction), ConfigError (options, --truth-srs) with the file and the field named.
// `progress` hears the stages (read, resample, masks, each score); a false return stops with
// Error("eval: cancelled").
EvalReport EvaluateDsm(const EvalInputs& inputs,
                       const EvalOptions& options,
                       const util::ProgressFn& progress = util::NoProgress());

// The headline score's registered DSM and signed error map as georeferenced rasters on the truth
// grid (NaN nodata), ready for io::WriteGeoRaster.
io::GeoRaster RegisteredDsmRaster(const EvalReport& report);
io::GeoRaster ErrorMapRaster(const EvalReport& report);

}  // namespace eogs::eval
