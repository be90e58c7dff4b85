// `eogs eval PRED TRUTH`: accuracy of a DSM against a truth DSM (LiDAR) with the DFC2019/EOGS
// protocol (shared grid, masks on the truth, NCC shift, mean vertical offset, clipping, metrics).
#include "command.h"
#include "commands.h"
#include "output_options.h"
#include "progress_printer.h"

#include "eval/dsm_evaluation.h"
#include "eval/eval_report.h"
#include "io/raster_io.h"
#include "util/error.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace eogs::app {
namespace {

class EvalCommand : public Command {
 public:
  const char* Name() const override { return "eval"; }
  const char* Description() const override {
    return "Score a DSM against a truth DSM (DFC2019/EOGS protocol: shared grid, water/tree "
           "masks, NCC registration, MAE, RMSE, NMAD, completeness)";
  }

  void AddArgs(CLI::App& app) override {
    app.add_option("PRED", inputs_.prediction_path, "Predicted DSM (GeoTIFF or any GDAL raster)")
        ->required();
    app.add_option("TRUTH", inputs_.truth_path, "Truth DSM (e.g. LiDAR <aoi>_DSM.tif)")->required();
    app.add_option("-o,--output", report_path_, "Write the JSON report to this file");
    app.add_option("--error-map",
                   error_map_path_,
                   "Write the signed error (registered prediction - truth) GeoTIFF");
    app.add_option("--registered",
                   registered_path_,
                   "Write the registered prediction on the truth grid as a GeoTIFF");
    app.add_option("--cls",
                   inputs_.classification_path,
                   "Classification raster on the truth grid (e.g. <aoi>_CLS.tif)");
    app.add_option("--water-classes",
                   options_.water_classes,
                   "Classification codes excluded from the scores")
        ->default_val(std::vector<int>{9})
        ->delimiter(',');
    app.add_option("--mask",
                   inputs_.mask_path,
                   "Keep/drop mask on the truth grid (0 = excluded, non-zero = kept; e.g. the "
                   "EOGS tree mask); scores are given with and without it");
    app.add_flag(
        "--no-register", no_register_, "No horizontal shift and no vertical offset before scoring");
    app.add_option("--max-shift",
                   options_.shift_search.max_shift_px,
                   "Largest horizontal shift searched, in truth pixels (-1 = no bound)")
        ->default_val(-1);
    app.add_option("--resampling",
                   resampling_,
                   "Resampling onto the truth grid: near, bilinear, cubic, average")
        ->default_val("bilinear");
    app.add_option("--truth-georef",
                   inputs_.truth_georef_path,
                   "DFC2019 sidecar (easting, northing of the lower-left corner, size, "
                   "resolution); default <truth stem>.txt when the truth has no geotransform");
    app.add_option("--truth-srs",
                   inputs_.truth_crs,
                   "CRS of the truth when the raster has none (e.g. EPSG:32617)");
    app.add_flag("--json", json_, "Print the JSON report on stdout instead of the summary");
    raster_output_.AddTo(app, "--error-map and --registered");
    AddOverwriteFlag(app, &overwrite_);
  }

  int Run(const GlobalOptions& global) override {
    // Outputs are checked first so that a bad path costs nothing and leaves nothing behind.
    const io::WriteGeoRasterOptions write_options = raster_output_.WriteOptions();
    CheckOutputPath("eval", "-o", report_path_, overwrite_);
    CheckOutputPath("eval", "--error-map", error_map_path_, overwrite_);
    CheckOutputPath("eval", "--registered", registered_path_, overwrite_);
    options_.register_dsm = !no_register_;
    options_.resampling = io::ParseResampling(resampling_);
    ProgressPrinter printer(global.progress && !global.quiet);
    const eval::EvalReport report =
        eval::EvaluateDsm(inputs_, options_, util::SubProgress(printer.Callback(), 0.0, 0.9));
    if (!registered_path_.empty()) {
      io::WriteGeoRaster(registered_path_, eval::RegisteredDsmRaster(report), write_options);
    }
    if (!error_map_path_.empty()) {
      io::WriteGeoRaster(error_map_path_, eval::ErrorMapRaster(report), write_options);
    }
    if (!report_path_.empty()) eval::WriteEvalReport(report_path_, report);
    printer.Update(1.0);
    if (json_) {
      std::fputs(eval::EvalReportJson(report).c_str(), stdout);
    } else {
      PrintSummary(report);
    }
    if (!global.quiet) {
      for (const auto& note : report.notes) std::fprintf(stderr, "Note: %s\n", note.c_str());
    }
    return 0;
  }

 private:
  static void PrintSummary(const eval::EvalReport& report) {
    std::printf("Prediction: %s\nTruth:      %s (%dx%d, %s, georeference from %s)\n",
                report.inputs.prediction_path.c_str(),
                report.inputs.truth_path.c_str(),
                report.truth_grid.width,
                report.truth_grid.height,
                io::CrsLabel(report.truth_grid.crs_wkt).c_str(),
                report.truth_georef_source.c_str());
    for (const auto& s : report.scores) {
      const auto& r = s.registration;
      const auto& e = s.errors;
      std::printf(
          "\n[%s]%s\n"
          "  MAE %.3f m  RMSE %.3f m  median %.3f m  NMAD %.3f m  p95|e| %.3f m  mean %.3f m\n"
          "  completeness %.4f  scored %ld of %ld evaluated pixels (%ld excluded by classes, "
          "%ld by mask)\n"
          "  shift dx=%d dy=%d px (east %.2f m, north %.2f m), vertical offset %+.3f m%s\n",
          s.name.c_str(),
          s.name == report.headline().name ? " (headline)" : "",
          e.mae_m,
          e.rmse_m,
          e.median_m,
          e.nmad_m,
          e.p95_abs_m,
          e.mean_m,
          s.completeness,
          s.pixels.scored,
          s.pixels.evaluated,
          s.pixels.excluded_by_classes,
          s.pixels.excluded_by_mask,
          r.shift.dx,
          r.shift.dy,
          r.shift_east_m,
          r.shift_north_m,
          r.vertical_offset_m,
          r.enabled ? "" : " (registration off)");
    }
  }

  eval::EvalInputs inputs_;
  eval::EvalOptions options_;
  std::string report_path_;
  std::string error_map_path_;
  std::string registered_path_;
  std::string resampling_ = "bilinear";
  bool no_register_ = false;
  bool json_ = false;
  RasterOutputOptions raster_output_;
  bool overwrite_ = false;
};

}  // namespace

std::unique_ptr<Command> MakeEvalCommand() { return std::make_unique<EvalCommand>(); }

}  // namespace eogs::app
