// `eogs train scene.json -o run/`: trains the EOGS Gaussian model of a scene manifest and
// writes model.ply, cameras.json, train_log.jsonl and train_report.json into the run folder.
// Option precedence: --preset (eogs = the built-in defaults, or eogspp) < --train-config < --set <
// explicit flags; with --resume, the checkpoint's options. The effective options are printed
// before training (unless --quiet).
#include "command.h"
#include "commands.h"
#include "progress_printer.h"
#include "train_args.h"

#include "io/scene_manifest.h"
#include "train/train_options.h"
#include "train/trainer.h"
#include "train/training_scene.h"
#include "util/error.h"

#include <nlohmann/json.hpp>

#include <cstdio>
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
    train_args_.Add(app);
    app.add_option("--checkpoint-every", checkpoint_every_, "Checkpoint every N iterations")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--resume",
                   resume_,
                   "Resume from the checkpoint.bin of this run folder, with the options it was "
                   "trained with (the command line may change only --iterations, "
                   "--checkpoint-every and --threads)")
        ->check(CLI::ExistingDirectory);
  }

  int Run(const GlobalOptions& global) override {
    train::TrainOptions options = train_args_.Resolve();
    if (checkpoint_every_) {
      options.checkpoint_every = *checkpoint_every_;
      options.Check("--checkpoint-every");
    }
    std::string origin = "preset " + train_args_.preset();
    if (!resume_.empty()) {
      // A resumed run trains with the options stored in its checkpoint; the command line may
      // change only --iterations, --checkpoint-every and --threads.
      const train::TrainOptions stored = train::ResumedTrainOptions(resume_, options);
      RejectResumeConflicts(stored, options);
      options = stored;
      origin = "resumed from " + resume_;
    }
    if (!global.quiet)
      std::printf(
          "effective options (%s): %s\n", origin.c_str(), train::TrainOptionsJson(options).c_str());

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
  // Throws when the command line sets an option that the checkpoint's run was trained with
  // differently (names each, with both values).
  void RejectResumeConflicts(const train::TrainOptions& stored,
                             const train::TrainOptions& given) const {
    const std::vector<std::string> conflicts =
        train_args_.GivenAmong(train::ResumeConflicts(stored, given));
    if (conflicts.empty()) return;
    const nlohmann::json here = nlohmann::json::parse(train::TrainOptionsJson(given));
    const nlohmann::json there = nlohmann::json::parse(train::TrainOptionsJson(stored));
    std::string names;
    for (const std::string& c : conflicts) {
      names += (names.empty() ? "train." : ", train.") + c + " (" + here[c].dump() + " here, " +
               there[c].dump() + " in the checkpoint)";
    }
    throw ConfigError(
        "train: --resume continues a run with the options it was trained with, but the command "
        "line changes " +
        names + "; drop those options, or train a new run folder without --resume [" + resume_ +
        "/checkpoint.bin]");
  }

  std::string scene_;
  std::string run_dir_;
  TrainArgs train_args_{"eogs"};
  std::optional<int> checkpoint_every_;
  std::string resume_;
};

}  // namespace

std::unique_ptr<Command> MakeTrainCommand() { return std::make_unique<TrainCommand>(); }

}  // namespace eogs::app
