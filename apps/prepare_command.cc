// `eogs prepare IMAGES... -o scene.json`: builds the scene manifest (pipeline/prepare.h) and
// prints the height range, the per-view affine-fit residuals and pointing corrections.
#include "command.h"
#include "commands.h"
#include "output_options.h"
#include "progress_printer.h"

#include "io/scene_manifest.h"
#include "pipeline/prepare.h"
#include "util/error.h"
#include "util/version.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace eogs::app {
namespace {

class PrepareCommand : public Command {
 public:
  const char* Name() const override { return "prepare"; }
  const char* Description() const override {
    return "Build the scene manifest: UTM frame, height range, affine/sun/nadir cameras, "
           "pointing correction, train/test split";
  }
  void AddArgs(CLI::App& app) override {
    app.add_option("images",
                   inputs_,
                   "Input views: rasters with an RPC (GeoTIFF/NITF, .RPB/_RPC.TXT sidecars) or "
                   "research-layout JSONs")
        ->required();
    app.add_option("-o,--output", output_, "Scene manifest to write (JSON)")->required();
    app.add_option("--height-range",
                   height_range_,
                   "Scene height range MIN MAX, metres above the WGS 84 ellipsoid (default: "
                   "estimated from tie points)")
        ->expected(2);
    app.add_option("--split-dir",
                   options_.split_dir,
                   "Folder with train.txt/test.txt (default: beside the views' JSONs)");
    app.add_option("--rpc-json-dir",
                   options_.rpc_json_dir,
                   "Folder of <image stem>.json research JSONs whose RPC replaces the rasters'");
    app.add_flag("--no-pointing-correction",
                 no_pointing_correction_,
                 "Do not estimate the per-view pointing correction (default: on for raw RPCs, off "
                 "for bundle-adjusted JSON RPCs)");
    app.add_flag("--pointing-correction",
                 force_pointing_correction_,
                 "Estimate the pointing correction even for bundle-adjusted RPCs");
    app.add_option("--height-bottom-margin",
                   options_.height_range.bottom_margin_m,
                   "Metres below the low tie-point height percentile (the ground is densely "
                   "sampled; box below it costs accuracy)")
        ->capture_default_str();
    app.add_option("--height-top-margin",
                   options_.height_range.top_margin_min_m,
                   "Least metres above the high tie-point height percentile")
        ->capture_default_str();
    app.add_option("--height-top-margin-fraction",
                   options_.height_range.top_margin_fraction,
                   "The margin above the high percentile grows to this fraction of the sampled "
                   "relief (high - low percentile) when that is larger: tall isolated buildings "
                   "get few tie points")
        ->capture_default_str();
    app.add_flag("--json", json_, "Print the report as JSON on stdout");
    AddOverwriteFlag(app, &overwrite_);
  }

  int Run(const GlobalOptions& global) override {
    if (no_pointing_correction_ && force_pointing_correction_) {
      throw ConfigError(
          "prepare: --no-pointing-correction and --pointing-correction exclude each other");
    }
    CheckOutputPath("prepare", "-o", output_, overwrite_);
    if (height_range_.size() == 2) options_.height_range_m = {height_range_[0], height_range_[1]};
    if (no_pointing_correction_) {
      options_.pointing_correction = pipeline::PointingCorrectionMode::kOff;
    } else if (force_pointing_correction_) {
      options_.pointing_correction = pipeline::PointingCorrectionMode::kOn;
    }
    options_.eogs_version = kVersion;
    ProgressPrinter printer(global.progress && !global.quiet);
    pipeline::PrepareReport report;
    const io::SceneManifest manifest =
        pipeline::PrepareScene(inputs_, options_, printer.Callback(), &report);
    io::WriteSceneManifest(manifest, output_);
    printer.Update(1.0);
    if (json_) {
      PrintJson(manifest, report);
    } else if (!global.quiet) {
      PrintText(manifest, report);
    }
    return 0;
  }

 private:
  void PrintText(const io::SceneManifest& manifest, const pipeline::PrepareReport& report) const {
    const io::HeightRange& range = manifest.height_range;
    std::printf("UTM zone %d%s (EPSG:%d), heights ellipsoidal (WGS 84)\n",
                manifest.frame.utm_zone,
                manifest.frame.north ? "N" : "S",
                manifest.frame.epsg);
    std::printf("height range: %.2f .. %.2f m (%s", range.min_m, range.max_m, range.method.c_str());
    if (range.method == "tie_points") {
      std::printf(": %d points, percentiles %g/%g, margins %g m below, %.2f m above",
                  range.num_points,
                  range.low_percentile,
                  range.high_percentile,
                  range.margin_m,
                  range.top_margin_m);
    }
    std::printf(")\n");
    if (report.num_pairs > 0) {
      std::printf("tie points: %d pairs, %d verified matches, %d tracks\n",
                  report.num_pairs,
                  report.num_verified_matches,
                  report.num_tie_point_tracks);
    }
    std::printf("pointing correction: %s", report.pointing_correction_reason.c_str());
    if (report.pointing_correction_applied) {
      std::printf(" (tie-point rms %.3f -> %.3f px)",
                  report.pointing_rms_before_px,
                  report.pointing_rms_after_px);
    }
    std::printf("\n%-24s %-7s %8s %8s %9s %9s %8s %6s\n",
                "view",
                "split",
                "fit_rms",
                "fit_max",
                "corr_col",
                "corr_row",
                "corr_rms",
                "ties");
    for (const io::ManifestView& view : manifest.views) {
      std::printf("%-24s %-7s %8.4f %8.4f",
                  view.name.c_str(),
                  view.split.c_str(),
                  view.fit_residual.rms_px,
                  view.fit_residual.max_px);
      if (view.pointing_correction) {
        std::printf(" %+9.3f %+9.3f %8.3f %6d",
                    view.pointing_correction->col_px,
                    view.pointing_correction->row_px,
                    view.pointing_correction->residual_px,
                    view.pointing_correction->num_tie_points);
      }
      std::printf("\n");
    }
    std::printf("wrote %s\n", output_.c_str());
  }

  void PrintJson(const io::SceneManifest& manifest, const pipeline::PrepareReport& report) const {
    nlohmann::json json;
    json["output"] = output_;
    json["height_range"] = {{"min_m", manifest.height_range.min_m},
                            {"max_m", manifest.height_range.max_m},
                            {"method", manifest.height_range.method},
                            {"num_points", manifest.height_range.num_points}};
    json["tie_points"] = {{"pairs", report.num_pairs},
                          {"verified_matches", report.num_verified_matches},
                          {"tracks", report.num_tie_point_tracks}};
    json["pointing_correction"] = {{"applied", report.pointing_correction_applied},
                                   {"reason", report.pointing_correction_reason}};
    nlohmann::json views = nlohmann::json::array();
    for (const io::ManifestView& view : manifest.views) {
      nlohmann::json entry = {{"name", view.name},
                              {"split", view.split},
                              {"fit_rms_px", view.fit_residual.rms_px},
                              {"fit_max_px", view.fit_residual.max_px}};
      if (view.pointing_correction) {
        entry["pointing_correction_px"] = {
            {"col", view.pointing_correction->col_px},
            {"row", view.pointing_correction->row_px},
            {"residual_px", view.pointing_correction->residual_px},
            {"num_tie_points", view.pointing_correction->num_tie_points}};
      }
      views.push_back(entry);
    }
    json["views"] = views;
    std::printf("%s\n", json.dump(2).c_str());
  }

  std::vector<std::string> inputs_;
  std::string output_;
  std::vector<double> height_range_;
  bool no_pointing_correction_ = false;
  bool force_pointing_correction_ = false;
  bool json_ = false;
  bool overwrite_ = false;
  pipeline::PrepareOptions options_;
};

}  // namespace

std::unique_ptr<Command> MakePrepareCommand() { return std::make_unique<PrepareCommand>(); }

}  // namespace eogs::app
