// `eogs run IMAGES... -o OUT/`: the main job (prepare -> train -> TSDF and nadir DSMs -> mesh ->
// orthophoto -> eval when a truth is given), resumable: re-running skips the stages whose inputs
// and options are unchanged and resumes an interrupted training from its checkpoint; --force redoes
// everything.
#include "command.h"
#include "commands.h"
#include "progress_printer.h"
#include "train_args.h"

#include "train/train_options.h"
#include "util/error.h"
#include "util/parallel.h"
#include "workflow/run_pipeline.h"

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace eogs::app {
namespace {

class RunCommand : public Command {
 public:
  const char* Name() const override { return "run"; }
  const char* Description() const override {
    return "The main job: images with RPCs -> scene manifest -> trained model -> DSM GeoTIFFs "
           "(TSDF and nadir), mesh (PLY, glb), orthophoto and (with --truth) accuracy report, in "
           "one resumable output folder";
  }

  void AddArgs(CLI::App& app) override {
    app.add_option("IMAGES",
                   options_.inputs,
                   "Input views (rasters with RPCs or research-layout JSONs), a scene manifest "
                   "from 'eogs prepare', or one folder holding the views")
        ->required();
    app.add_option("-o,--output", options_.output_dir, "Output folder (created if missing)")
        ->required();
    train_args_.Add(app);
    app.add_option("--checkpoint-every",
                   options_.checkpoint_every,
                   "Training checkpoint interval, iterations (what an interruption can lose)")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    app.add_option("--height-range",
                   height_range_,
                   "Scene height range MIN MAX, metres above the WGS 84 ellipsoid (default: "
                   "estimated from tie points)")
        ->expected(2);
    app.add_option("--split-dir", options_.prepare.split_dir, "Folder with train.txt/test.txt");
    app.add_option("--rpc-json-dir",
                   options_.prepare.rpc_json_dir,
                   "Folder of <image stem>.json research JSONs whose RPC replaces the rasters'");
    app.add_flag("--no-pointing-correction",
                 no_pointing_correction_,
                 "Do not estimate the per-view pointing correction in prepare");
    app.add_option("--tr,--cell-size", options_.dsm.cell_size_m, "DSM cell size, metres")
        ->capture_default_str();
    app.add_option("--truth", options_.truth_path, "Truth DSM to score the DSM against")
        ->check(CLI::ExistingFile);
    app.add_option("--cls",
                   options_.classification_path,
                   "Classification raster on the truth grid (water classes excluded)")
        ->check(CLI::ExistingFile);
    app.add_option("--mask", options_.mask_path, "Keep/drop mask on the truth grid (0 = dropped)")
        ->check(CLI::ExistingFile);
    app.add_option("--truth-srs",
                   options_.truth_crs,
                   "CRS of a truth raster without one (default: the scene's UTM zone)");
    app.add_flag("--force", options_.force, "Redo every stage, even those up to date");
  }

  int Run(const GlobalOptions& global) override {
    options_.train = train_args_.Resolve();
    options_.preset = train_args_.preset();
    const util::ThreadLimit limit(options_.train.threads);  // every stage, not only training
    if (height_range_.size() == 2) {
      options_.prepare.height_range_m = {height_range_[0], height_range_[1]};
    }
    if (no_pointing_correction_) {
      options_.prepare.pointing_correction = pipeline::PointingCorrectionMode::kOff;
    }

    const bool talk = !global.quiet;
    ProgressPrinter printer(global.progress);
    workflow::RunCallbacks callbacks;
    callbacks.progress = printer.Callback();
    callbacks.stage_started = [&](const std::string& stage, int index, int count) {
      if (talk && !global.progress)
        std::fprintf(stderr, "[%d/%d] %s\n", index + 1, count, stage.c_str());
    };
    const workflow::RunResult result = workflow::RunPipeline(options_, callbacks);
    if (talk) {
      for (const workflow::StageResult& s : result.stages) {
        std::printf("%-8s %-14s %8.1f s  %s\n",
                    s.name.c_str(),
                    s.status.c_str(),
                    s.wall_s,
                    s.detail.c_str());
      }
      for (const workflow::DsmScoreSummary& s : result.scores) {
        std::printf(
            "accuracy of %s (%s): MAE %.3f m, RMSE %.3f m, NMAD %.3f m, completeness %.4f\n",
            s.dsm.c_str(),
            s.mask.c_str(),
            s.mae_m,
            s.rmse_m,
            s.nmad_m,
            s.completeness);
      }
      std::printf("report: %s (%.1f s)\n", result.report_path.c_str(), result.wall_s);
    }
    return 0;
  }

 private:
  workflow::RunOptions options_;
  TrainArgs train_args_{"eogspp"};
  std::vector<double> height_range_;
  bool no_pointing_correction_ = false;
};

}  // namespace

std::unique_ptr<Command> MakeRunCommand() { return std::make_unique<RunCommand>(); }

}  // namespace eogs::app
