#include "eval/eval_report.h"

#include "util/error.h"
#include "util/version.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace eogs::eval {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json NumberOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json PathOrNull(const std::string& path) { return path.empty() ? json(nullptr) : json(path); }

json ScoreJson(const DsmScore& s) {
  const RegistrationResult& r = s.registration;
  const ErrorStatistics& e = s.errors;
  return {
      {"name", s.name},
      {"classes_applied", s.classes_applied},
      {"mask_applied", s.mask_applied},
      {"completeness", s.completeness},
      {"registration",
       {{"enabled", r.enabled},
        {"shift_px", {{"dx", r.shift.dx}, {"dy", r.shift.dy}}},
        {"shift_m", {{"east", r.shift_east_m}, {"north", r.shift_north_m}}},
        {"vertical_offset_m", r.vertical_offset_m},
        {"ncc", NumberOrNull(r.ncc)},
        {"pyramid_levels", r.pyramid_levels}}},
      {"metrics",
       {{"mae_m", NumberOrNull(e.mae_m)},
        {"rmse_m", NumberOrNull(e.rmse_m)},
        {"mean_m", NumberOrNull(e.mean_m)},
        {"median_m", NumberOrNull(e.median_m)},
        {"nmad_m", NumberOrNull(e.nmad_m)},
        {"p95_abs_m", NumberOrNull(e.p95_abs_m)},
        {"max_abs_m", NumberOrNull(e.max_abs_m)}}},
      {"pixels",
       {{"grid", s.pixels.grid},
        {"truth_valid", s.pixels.truth_valid},
        {"excluded_by_classes", s.pixels.excluded_by_classes},
        {"excluded_by_mask", s.pixels.excluded_by_mask},
        {"evaluated", s.pixels.evaluated},
        {"prediction_valid", s.pixels.prediction_valid},
        {"scored", s.pixels.scored}}},
  };
}

}  // namespace

std::string EvalReportJson(const EvalReport& report) {
  const EvalOptions& o = report.options;
  json scores = json::object();
  for (const DsmScore& s : report.scores) scores[s.name] = ScoreJson(s);
  const json doc = {
      {"schema_version", kEvalReportSchemaVersion},
      {"tool", {{"name", "eogs"}, {"version", kVersion}, {"git_sha", kGitSha}}},
      {"error_convention", "prediction minus truth, metres"},
      {"prediction",
       {{"path", report.inputs.prediction_path},
        {"width", report.prediction_width},
        {"height", report.prediction_height},
        {"crs", io::CrsLabel(report.prediction_crs_wkt)},
        {"resampled", report.prediction_resampled}}},
      {"truth",
       {{"path", report.inputs.truth_path},
        {"width", report.truth_grid.width},
        {"height", report.truth_grid.height},
        {"crs", io::CrsLabel(report.truth_grid.crs_wkt)},
        {"geotransform", report.truth_grid.geotransform},
        {"georeference_source", report.truth_georef_source},
        {"georeference_sidecar", PathOrNull(report.truth_georef_path)}}},
      {"exclusions",
       {{"classification", PathOrNull(report.inputs.classification_path)},
        {"excluded_classes", o.water_classes},
        {"mask", PathOrNull(report.inputs.mask_path)},
        {"mask_convention", "0 = excluded, non-zero = kept"}}},
      {"options",
       {{"register", o.register_dsm},
        {"search_radius_px", o.shift_search.search_radius_px},
        {"min_pyramid_size_px", o.shift_search.min_pyramid_size_px},
        {"max_shift_px", o.shift_search.max_shift_px},
        {"clip_margin_m", o.clip_margin_m},
        {"resampling", io::ResamplingName(o.resampling)}}},
      {"headline", report.headline().name},
      {"scores", scores},
      {"notes", report.notes},
  };
  return doc.dump(2) + "\n";
}

void WriteEvalReport(const std::string& path, const EvalReport& report) {
  auto fail = [&path](const std::string& why) {
    throw IoError("eval: cannot write '" + path + "': " + why);
  };
  const std::string text = EvalReportJson(report);
  const fs::path target(path);
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(folder)) fail("folder '" + folder.string() + "' does not exist");
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(temporary, ec);
      fail("write failed (disk full or no permission)");
    }
  }
  std::error_code ec;
  fs::rename(temporary, target, ec);
  if (ec) {
    fs::remove(temporary, ec);
    fail(ec.message());
  }
}

}  // namespace eogs::eval
