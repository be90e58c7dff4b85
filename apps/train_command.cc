// `eogs train scene.json -o run/`: trains the EOGS Gaussian model of a scene manifest and
// writes model.ply, cameras.json, train_log.jsonl and train_report.json into the run folder.
// Option precedence: --preset (eogs = the built-in defaults, or eogspp) < --config < --set <
// explicit flags. The effective options are printed before training (unless --quiet).
#include "command.h"
#include "commands.h"
#include "progress_printer.h"

#include "io/scene_manifest.h"
#include "train/train_options.h"
#include "train/trainer.h"
#include "train/training_scene.h"
#include "util/error.h"

#include <cstdio>
#include <malloc.h>
#include <optional>
#include <string>
#include <vector>

namespace eogs::app {
namespace {

class TrainCommand : public Command {
 public:
  const char* Name() const override { return "train"; }
  const char* Description() const override {
    return "Train the EOGS Gaussian model of a scene manifest (writes run/model.ply, "
           "cameras.json, train_log.jsonl, train_report.json)";
  }

  void AddArgs(CLI::App& app) override {
    app.add_option("scene", scene_, "Scene manifest written by 'eogs prepare'")
        ->required()
        ->check(CLI::ExistingFile);
    app.add_option("-o,--output", run_dir_, "Run folder (created if missing)")->required();
    app.add_option("--preset",
                   preset_,
                   "Option preset: eogs (EOGS baseline, 5000 iterations) or eogspp (EOGS++: "
                   "3pan, opacity reset, early stopping, flow correction, at most 40000 "
                   "iterations)")
        ->check(CLI::IsMember(train::PresetNames()));
    app.add_option("--config", config_, "Config JSON (schemas/train_config.schema.json)")
        ->check(CLI::ExistingFile);
    app.add_option("--set", sets_, "Override one option: --set train.iterations=500 (repeatable)");
    app.add_option("--mode", mode_, "Image mode")->check(CLI::IsMember({"rgb", "3pan", "pan1"}));
    app.add_option("--iterations", iterations_, "Total iterations")->check(CLI::PositiveNumber);
    app.add_option("--seed", seed_, "Random seed");
    app.add_option("--threads", threads_, "Worker threads (0 = all)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--checkpoint-every", checkpoint_every_, "Checkpoint every N iterations")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--resume", resume_, "Resume from the checkpoint.bin of this run folder")
        ->check(CLI::ExistingDirectory);
  }

  int Run(const GlobalOptions& global) override {
    train::TrainOptions options = train::PresetOptions(preset_);
    if (!config_.empty()) options = train::ReadTrainConfig(config_, options);
    for (const std::string& s : sets_) train::ApplyTrainOverride(s, &options);
    if (mode_) options.mode = *mode_;
    if (iterations_) options.iterations = *iterations_;
    if (seed_) options.seed = *seed_;
    if (threads_) options.threads = *threads_;
    if (checkpoint_every_) options.checkpoint_every = *checkpoint_every_;
    options.Check(config_.empty() ? "command line" : config_);
    if (!global.quiet)
      std::printf("effective options (preset %s): %s\n",
                  preset_.c_str(),
                  train::TrainOptionsJson(options).c_str());

    // Keep freed memory in the heap: every iteration allocates and frees renders, gradient
    // images and per-Gaussian buffers of many MB, and glibc would otherwise return them to the
    // OS, so each iteration paid page faults on first touch (measured: SSIM on 800 × 800 × 3
    // went from 1.26 s to 0.26 s per forward+backward on this machine).
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    const io::SceneManifest manifest = io::ReadSceneManifest(scene_);
    const train::TrainingScene scene = train::LoadTrainingScene(manifest, options);
    ProgressPrinter printer(global.progress);
    train::TrainControl control;
    control.run_dir = run_dir_;
    control.resume_from = resume_;
    control.scene_manifest = scene_;
    control.progress = printer.Callback();
    const train::TrainReport r = train::Train(scene, options, control);
    if (!global.quiet) {
      std::printf(
          "trained %d iterations (%d this run) in %.1f s; %llu -> %llu Gaussians; final "
          "photometric loss %.4f; peak memory %.2f GB\nstopped: %s\nrun folder: %s\n",
          r.iterations,
          r.iterations - r.start_iteration,
          r.wall_time_s,
          static_cast<unsigned long long>(r.num_initial),
          static_cast<unsigned long long>(r.num_final),
          r.final_losses.photometric,
          r.peak_rss_bytes / 1e9,
          r.stop_reason.c_str(),
          run_dir_.c_str());
    }
    return 0;
  }

 private:
  std::string scene_;
  std::string run_dir_;
  std::string preset_ = "eogs";
  std::string config_;
  std::vector<std::string> sets_;
  std::optional<std::string> mode_;
  std::optional<int> iterations_;
  std::optional<std::uint64_t> seed_;
  std::optional<int> threads_;
  std::optional<int> checkpoint_every_;
  std::string resume_;
};

}  // namespace

std::unique_ptr<Command> MakeTrainCommand() { return std::make_unique<TrainCommand>(); }

}  // namespace eogs::app
