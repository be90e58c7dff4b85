#include "eval/dsm_evaluation.h"

#include "util/error.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace eogs::eval {
namespace {

namespace fs = std::filesystem;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

std::string Num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

std::string BoundsText(const std::array<double, 4>& b) {
  return "[" + Num(b[0]) + ", " + Num(b[1]) + ", " + Num(b[2]) + ", " + Num(b[3]) + "]";
}

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// Extent inside longitude/latitude ranges with sub-centimetre "pixels": degrees, not metres.
bool LooksLikeDegrees(const io::RasterGrid& grid) {
  const auto b = io::GridBounds(grid);
  const double pixel = std::max(std::abs(grid.geotransform[1]), std::abs(grid.geotransform[5]));
  return b[0] >= -360.0 && b[2] <= 360.0 && b[1] >= -90.0 && b[3] <= 90.0 && pixel < 0.01;
}

util::ImageF FirstBand(const io::GeoRaster& raster) {
  util::ImageF band(1, raster.height(), raster.width());
  std::copy(raster.data.plane(0), raster.data.plane(0) + raster.data.plane_size(), band.plane(0));
  return band;
}

bool AnyFinite(const util::ImageF& image) {
  return std::any_of(
      image.data().begin(), image.data().end(), [](float v) { return std::isfinite(v); });
}

// Reads a classification or mask raster that must lie on the truth grid.
util::ImageF ReadOnTruthGrid(const std::string& path,
                             const std::string& what,
                             const std::string& option,
                             const io::RasterGrid& truth_grid,
                             const std::string& truth_path) {
  const io::GeoRaster raster = io::ReadGeoRaster(path);
  if (raster.width() != truth_grid.width || raster.height() != truth_grid.height) {
    throw InputError("eval: the " + what + " '" + path + "' is " +
                     SizeText(raster.width(), raster.height()) + " pixels but the truth '" +
                     truth_path + "' is " + SizeText(truth_grid.width, truth_grid.height) +
                     "; expected a raster on the truth's grid (" + option +
                     " size=" + SizeText(raster.width(), raster.height()) + ") [" + path + "]");
  }
  return FirstBand(raster);
}

}  // namespace

void EvalOptions::Check() const {
  shift_search.Check();
  if (!(clip_margin_m >= 0.0)) {
    throw ConfigError(
        "eval: the clipping margin must be >= 0 m (clip_margin_m=" + Num(clip_margin_m) + ")");
  }
  for (const int code : water_classes) {
    if (code < 0 || code > 255) {
      throw ConfigError("eval: classification codes must be in [0, 255] (water_classes=" +
                        std::to_string(code) + ")");
    }
  }
}

std::array<double, 6> Dfc2019Georef::Geotransform() const {
  return {easting_m, resolution_m, 0.0, northing_m + size_px * resolution_m, 0.0, -resolution_m};
}

Dfc2019Georef ReadDfc2019Georef(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw InputError("eval: cannot open the truth georeferencing sidecar '" + path +
                     "'; expected a DFC2019 <aoi>_DSM.txt (easting, northing of the lower-left "
                     "corner, size in pixels, resolution) [" +
                     path + "]");
  }
  std::vector<double> values;
  std::string token;
  while (in >> token) {
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0' || !std::isfinite(v)) {
      throw InputError("eval: '" + token +
                       "' in the georeferencing sidecar is not a number; "
                       "expected 4 numbers: easting, northing, size, resolution [" +
                       path + "]");
    }
    values.push_back(v);
  }
  if (values.size() != 4) {
    throw InputError("eval: the georeferencing sidecar holds " + std::to_string(values.size()) +
                     " numbers; expected 4: easting, northing of the lower-left corner, size in "
                     "pixels, resolution [" +
                     path + "]");
  }
  Dfc2019Georef georef;
  georef.easting_m = values[0];
  georef.northing_m = values[1];
  georef.resolution_m = values[3];
  if (values[2] < 1.0 || values[2] != std::round(values[2])) {
    throw InputError("eval: the sidecar's size must be a positive whole number of pixels (size=" +
                     Num(values[2]) + ") [" + path + "]");
  }
  georef.size_px = static_cast<int>(values[2]);
  if (!(georef.resolution_m > 0.0)) {
    throw InputError("eval: the sidecar's resolution must be > 0 (resolution=" + Num(values[3]) +
                     ") [" + path + "]");
  }
  return georef;
}

DsmScore ScoreOnTruthGrid(const util::ImageF& truth,
                          const util::ImageF& prediction,
                          const EvalOptions& options) {
  EOGS_CHECK(truth.channels() == 1 && prediction.channels() == 1);
  EOGS_CHECK(truth.height() == prediction.height() && truth.width() == prediction.width());
  DsmScore score;
  const std::size_t n = truth.data().size();
  double truth_min = std::numeric_limits<double>::infinity();
  double truth_max = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const float t = truth.data()[i];
    if (!std::isfinite(t)) continue;
    ++score.pixels.evaluated;
    truth_min = std::min(truth_min, static_cast<double>(t));
    truth_max = std::max(truth_max, static_cast<double>(t));
    if (std::isfinite(prediction.data()[i])) ++score.pixels.prediction_valid;
  }
  if (score.pixels.evaluated == 0) {
    throw InputError("eval: no valid truth pixel is left after the exclusions (classes, mask)");
  }
  if (score.pixels.prediction_valid == 0) {
    throw InputError("eval: the prediction has no valid height on any valid truth pixel");
  }
  score.completeness = static_cast<double>(score.pixels.prediction_valid) /
                       static_cast<double>(score.pixels.evaluated);

  util::ImageF shifted = prediction;
  score.registration.enabled = options.register_dsm;
  score.registration.ncc = std::numeric_limits<double>::quiet_NaN();
  if (options.register_dsm) {
    const ShiftSearchResult found = FindShiftNcc(truth, prediction, options.shift_search);
    score.registration.shift = found.shift;
    score.registration.ncc = found.ncc;
    score.registration.pyramid_levels = found.levels;
    shifted = ApplyShift(prediction, found.shift);
    const double offset = MeanVerticalOffset(truth, shifted);
    score.registration.vertical_offset_m = std::isfinite(offset) ? offset : 0.0;
  } else {
    score.registration.ncc = NanAwareNcc(truth, prediction, PixelShift{});
  }

  // Registered heights in double (no second float rounding), clipped, then the errors.
  const double low = truth_min - options.clip_margin_m;
  const double high = truth_max + options.clip_margin_m;
  const double offset = score.registration.vertical_offset_m;
  score.registered = util::ImageF(1, truth.height(), truth.width(), kNaN);
  score.error = util::ImageF(1, truth.height(), truth.width(), kNaN);
  std::vector<double> errors;
  errors.reserve(static_cast<std::size_t>(score.pixels.prediction_valid));
  for (std::size_t i = 0; i < n; ++i) {
    const float p = shifted.data()[i];
    if (!std::isfinite(p)) continue;
    const double registered = std::clamp(static_cast<double>(p) + offset, low, high);
    score.registered.data()[i] = static_cast<float>(registered);
    const float t = truth.data()[i];
    if (!std::isfinite(t)) continue;
    const double e = registered - static_cast<double>(t);
    score.error.data()[i] = static_cast<float>(e);
    errors.push_back(e);
  }
  score.pixels.scored = static_cast<long>(errors.size());
  score.errors = ComputeErrorStatistics(errors);
  return score;
}

EvalReport EvaluateDsm(const EvalInputs& inputs,
                       const EvalOptions& options,
                       const util::ProgressFn& progress) {
  options.Check();
  auto report_progress = [&progress](double fraction, const char* stage) {
    if (!progress(fraction, stage)) throw Error("eval: cancelled");
  };
  report_progress(0.0, "reading the truth");
  EvalReport report;
  report.inputs = inputs;
  report.options = options;

  // Truth and its georeferencing.
  io::GeoRaster truth = io::ReadGeoRaster(inputs.truth_path);
  if (truth.bands() > 1) report.notes.push_back("the truth has several bands; band 1 is used");
  std::string sidecar = inputs.truth_georef_path;
  if (sidecar.empty() && !truth.has_geotransform) {
    const fs::path beside = fs::path(inputs.truth_path).replace_extension(".txt");
    if (fs::exists(beside)) sidecar = beside.string();
  }
  if (!sidecar.empty()) {
    const Dfc2019Georef georef = ReadDfc2019Georef(sidecar);
    if (georef.size_px != truth.width() || georef.size_px != truth.height()) {
      throw InputError("eval: the georeferencing sidecar '" + sidecar + "' describes " +
                       SizeText(georef.size_px, georef.size_px) + " pixels but the truth '" +
                       inputs.truth_path + "' is " + SizeText(truth.width(), truth.height()) +
                       "; expected the same size (size=" + std::to_string(georef.size_px) + ") [" +
                       sidecar + "]");
    }
    if (truth.has_geotransform) {
      report.notes.push_back("the truth's own geotransform is replaced by the sidecar's");
    }
    truth.geotransform = georef.Geotransform();
    truth.has_geotransform = true;
    report.truth_georef_source = "sidecar";
    report.truth_georef_path = sidecar;
  } else if (truth.has_geotransform) {
    report.truth_georef_source = "raster";
  } else {
    throw InputError("eval: the truth '" + inputs.truth_path +
                     "' has no georeferencing (no geotransform) and no DFC2019 sidecar '" +
                     fs::path(inputs.truth_path).replace_extension(".txt").string() +
                     "' beside it; give --truth-georef FILE (easting, northing of the lower-left "
                     "corner, size, resolution) and --truth-srs (e.g. EPSG:32617) [" +
                     inputs.truth_path + "]");
  }
  if (!inputs.truth_crs.empty()) {
    const std::string wkt = io::CrsWktFromUserInput(inputs.truth_crs, "--truth-srs");
    if (!truth.crs_wkt.empty() && !io::IsSameCrs(wkt, truth.crs_wkt)) {
      report.notes.push_back("the truth's CRS " + io::CrsLabel(truth.crs_wkt) +
                             " is replaced by --truth-srs " + inputs.truth_crs);
    }
    truth.crs_wkt = wkt;
  }

  // Prediction.
  report_progress(0.1, "reading the prediction");
  const io::GeoRaster prediction_file = io::ReadGeoRaster(inputs.prediction_path);
  const std::string& pred_path = inputs.prediction_path;
  report.prediction_width = prediction_file.width();
  report.prediction_height = prediction_file.height();
  report.prediction_crs_wkt = prediction_file.crs_wkt;
  if (prediction_file.bands() > 1) {
    report.notes.push_back("the prediction has several bands; band 1 is used");
  }
  io::GeoRaster prediction = prediction_file;
  prediction.data = FirstBand(prediction_file);
  if (!AnyFinite(prediction.data)) {
    throw InputError("eval: the prediction '" + pred_path +
                     "' has no valid height: every cell is nodata or NaN; expected a DSM with "
                     "finite heights [" +
                     pred_path + "]");
  }
  if (!prediction.has_geotransform) {
    throw InputError("eval: the prediction '" + pred_path +
                     "' has no georeferencing (no geotransform); expected a georeferenced DSM "
                     "GeoTIFF [" +
                     pred_path + "]");
  }
  if (truth.crs_wkt.empty() && !prediction.crs_wkt.empty()) {
    throw InputError("eval: the truth '" + inputs.truth_path +
                     "' has no CRS while the prediction "
                     "is in " +
                     io::CrsLabel(prediction.crs_wkt) +
                     "; give the truth's CRS with --truth-srs (e.g. EPSG:32617) [" +
                     inputs.truth_path + "]");
  }
  const io::RasterGrid truth_grid = io::GridOf(truth);
  const bool truth_projected = !truth.crs_wkt.empty() && !io::IsGeographicCrs(truth.crs_wkt);
  const io::RasterGrid pred_grid = io::GridOf(prediction);
  const auto pred_own_bounds = io::GridBounds(pred_grid);
  if (prediction.crs_wkt.empty()) {
    if (truth_projected && LooksLikeDegrees(pred_grid)) {
      throw InputError("eval: the prediction '" + pred_path +
                       "' has no CRS and its georeferencing looks like degrees (extent " +
                       BoundsText(pred_own_bounds) + ", pixel " + Num(pred_grid.geotransform[1]) +
                       ") while the truth is in metres (" + io::CrsLabel(truth.crs_wkt) +
                       "); expected a DSM in the truth's CRS, or assign its CRS (e.g. "
                       "gdal_edit.py -a_srs EPSG:4326) [" +
                       pred_path + "]");
    }
    if (!truth.crs_wkt.empty()) {
      report.notes.push_back("the prediction has no CRS; it is taken to be in the truth's CRS " +
                             io::CrsLabel(truth.crs_wkt));
    }
    prediction.crs_wkt = truth.crs_wkt;
  } else if (io::IsGeographicCrs(prediction.crs_wkt) &&
             (pred_own_bounds[0] < -360.0 || pred_own_bounds[2] > 360.0 ||
              pred_own_bounds[1] < -90.0 || pred_own_bounds[3] > 90.0)) {
    throw InputError(
        "eval: the prediction '" + pred_path + "' is in the geographic CRS " +
        io::CrsLabel(prediction.crs_wkt) + " but its extent " + BoundsText(pred_own_bounds) +
        " is not in degrees; expected longitudes/latitudes, or the right CRS [" + pred_path + "]");
  }

  // Overlap, in the truth's CRS.
  const auto truth_bounds = io::GridBounds(truth_grid);
  std::array<double, 4> pred_bounds{};
  try {
    pred_bounds = io::GridBoundsIn(io::GridOf(prediction), truth.crs_wkt);
  } catch (const InputError& e) {
    throw InputError("eval: cannot place the prediction '" + pred_path +
                     "' in the truth's CRS: " + e.what() + " [" + pred_path + "]");
  }
  const bool overlap = pred_bounds[0] < truth_bounds[2] && pred_bounds[2] > truth_bounds[0] &&
                       pred_bounds[1] < truth_bounds[3] && pred_bounds[3] > truth_bounds[1];
  if (!overlap) {
    std::string hint;
    if (truth_projected && LooksLikeDegrees(pred_grid) &&
        !io::IsGeographicCrs(prediction.crs_wkt)) {
      hint = " (the prediction's coordinates look like degrees in a metric CRS)";
    }
    throw InputError("eval: the prediction '" + pred_path + "' does not overlap the truth '" +
                     inputs.truth_path + "'" + hint +
                     "; expected overlapping extents (prediction=" + BoundsText(pred_bounds) +
                     ", truth=" + BoundsText(truth_bounds) + " in " + io::CrsLabel(truth.crs_wkt) +
                     ") [" + pred_path + "]");
  }

  // Shared grid.
  report_progress(0.2, "resampling the prediction onto the truth grid");
  io::GeoRaster on_grid;
  try {
    on_grid = io::WarpToGrid(prediction, truth_grid, options.resampling);
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) + " [" + pred_path + "]");
  }
  report.prediction_resampled = !io::IsCellAligned(io::GridOf(prediction), truth_grid);
  report.truth_grid = truth_grid;
  const util::ImageF pred_on_truth = FirstBand(on_grid);

  // Exclusions, on the truth.
  report_progress(0.3, "masks");
  const util::ImageF truth_band = FirstBand(truth);
  const std::size_t n = truth_band.data().size();
  std::vector<bool> excluded_class(n, false);
  std::vector<bool> excluded_mask(n, false);
  if (!inputs.classification_path.empty()) {
    const util::ImageF cls = ReadOnTruthGrid(
        inputs.classification_path, "classification", "--cls", truth_grid, inputs.truth_path);
    for (std::size_t i = 0; i < n; ++i) {
      const float c = cls.data()[i];
      if (!std::isfinite(c)) continue;
      const int code = static_cast<int>(std::lround(c));
      excluded_class[i] =
          std::find(options.water_classes.begin(), options.water_classes.end(), code) !=
          options.water_classes.end();
    }
  }
  if (!inputs.mask_path.empty()) {
    const util::ImageF mask =
        ReadOnTruthGrid(inputs.mask_path, "mask", "--mask", truth_grid, inputs.truth_path);
    for (std::size_t i = 0; i < n; ++i) {
      const float m = mask.data()[i];
      excluded_mask[i] = !std::isfinite(m) || m == 0.0f;  // 0 (or nodata) = excluded
    }
  }

  PixelCounts base_counts;
  base_counts.grid = static_cast<long>(n);
  util::ImageF truth_without_mask = truth_band;
  util::ImageF truth_with_mask = truth_band;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(truth_band.data()[i])) continue;
    ++base_counts.truth_valid;
    if (excluded_class[i]) {
      ++base_counts.excluded_by_classes;
      truth_without_mask.data()[i] = kNaN;
      truth_with_mask.data()[i] = kNaN;
    } else if (excluded_mask[i]) {
      ++base_counts.excluded_by_mask;
      truth_with_mask.data()[i] = kNaN;
    }
  }
  if (base_counts.truth_valid == 0) {
    throw InputError("eval: the truth '" + inputs.truth_path +
                     "' has no valid height; expected a DSM with finite heights [" +
                     inputs.truth_path + "]");
  }

  auto score = [&](const util::ImageF& truth_kept, const std::string& name, bool with_mask) {
    DsmScore s;
    try {
      s = ScoreOnTruthGrid(truth_kept, pred_on_truth, options);
    } catch (const InputError& e) {
      throw InputError(std::string(e.what()) + " (score=" + name + ") [" + pred_path + "]");
    }
    s.name = name;
    s.classes_applied = !inputs.classification_path.empty();
    s.mask_applied = with_mask;
    s.pixels.grid = base_counts.grid;
    s.pixels.truth_valid = base_counts.truth_valid;
    s.pixels.excluded_by_classes = base_counts.excluded_by_classes;
    s.pixels.excluded_by_mask = with_mask ? base_counts.excluded_by_mask : 0;
    const auto& gt = truth_grid.geotransform;
    const PixelShift& d = s.registration.shift;
    s.registration.shift_east_m = d.dx * gt[1] + d.dy * gt[2];
    s.registration.shift_north_m = d.dx * gt[4] + d.dy * gt[5];
    return s;
  };
  const double score_share = inputs.mask_path.empty() ? 0.6 : 0.3;
  report_progress(0.4, "scoring without the mask");
  report.scores.push_back(score(truth_without_mask, "without_mask", false));
  if (!inputs.mask_path.empty()) {
    report_progress(0.4 + score_share, "scoring with the mask");
    report.scores.push_back(score(truth_with_mask, "with_mask", true));
  }
  report_progress(1.0, "scored");
  return report;
}

namespace {

io::GeoRaster OnTruthGrid(const EvalReport& report,
                          const util::ImageF& data,
                          const std::string& description) {
  io::GeoRaster raster;
  raster.data = data;
  raster.geotransform = report.truth_grid.geotransform;
  raster.has_geotransform = true;
  raster.crs_wkt = report.truth_grid.crs_wkt;
  raster.band_descriptions = {description};
  raster.band_units = {"metre"};
  const DsmScore& s = report.headline();
  raster.metadata["EOGS_EVAL_SCORE"] = s.name;
  raster.metadata["EOGS_EVAL_SHIFT_PX"] =
      std::to_string(s.registration.shift.dx) + " " + std::to_string(s.registration.shift.dy);
  raster.metadata["EOGS_EVAL_VERTICAL_OFFSET_M"] = Num(s.registration.vertical_offset_m);
  raster.metadata["EOGS_EVAL_MAE_M"] = Num(s.errors.mae_m);
  return raster;
}

}  // namespace

io::GeoRaster RegisteredDsmRaster(const EvalReport& report) {
  return OnTruthGrid(report,
                     report.headline().registered,
                     "registered prediction: heights in the truth's vertical datum (metres)");
}

io::GeoRaster ErrorMapRaster(const EvalReport& report) {
  return OnTruthGrid(
      report, report.headline().error, "signed error: registered prediction minus truth (metres)");
}

}  // namespace eogs::eval
