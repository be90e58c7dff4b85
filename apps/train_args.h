// Command-line options of training, shared by `eogs train` and `eogs run`. Precedence:
// --preset < --train-config < --set < explicit flags. (--config is GDAL's KEY VALUE, as in
// every eogs command.)
#pragma once

#include "train/train_options.h"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace eogs::app {

class TrainArgs {
 public:
  explicit TrainArgs(std::string default_preset) : preset_(std::move(default_preset)) {}

  void Add(CLI::App& app) {
    preset_option_ =
        app.add_option("--preset",
                       preset_,
                       "Option preset: eogs (EOGS baseline, 5000 iterations) or eogspp (EOGS++: "
                       "3pan (a PAN band repeated, 3 bands as they are), opacity reset, early "
                       "stopping, flow correction, at most 40000 iterations)")
            ->check(CLI::IsMember(train::PresetNames()))
            ->capture_default_str();
    app.add_option(
           "--train-config", config_, "Training config JSON (schemas/train_config.schema.json)")
        ->check(CLI::ExistingFile);
    app.add_option("--set", sets_, "Override one option: --set train.iterations=500 (repeatable)");
    app.add_option("--mode", mode_, "Image mode")->check(CLI::IsMember({"rgb", "3pan", "pan1"}));
    app.add_option("--iterations", iterations_, "Total iterations")->check(CLI::PositiveNumber);
    app.add_option("--seed", seed_, "Random seed");
    app.add_option("--threads", threads_, "Worker threads (0 = all)")
        ->check(CLI::NonNegativeNumber);
  }

  // The effective options. Throws ConfigError / InputError naming the option or the file.
  train::TrainOptions Resolve() const {
    train::TrainOptions options = train::PresetOptions(preset_);
    if (!config_.empty()) options = train::ReadTrainConfig(config_, options);
    for (const std::string& s : sets_) train::ApplyTrainOverride(s, &options);
    if (mode_) options.mode = *mode_;
    if (iterations_) options.iterations = *iterations_;
    if (seed_) options.seed = *seed_;
    if (threads_) options.threads = *threads_;
    options.Check(config_.empty() ? "command line" : config_);
    return options;
  }

  const std::string& preset() const { return preset_; }

  // Of `keys` (option names as in the config JSON), those the command line sets: all of them
  // with an explicit --preset or a --train-config, else those of --set, --mode and --seed.
  // (--iterations and --threads are left out: a resumed run may change them.)
  std::vector<std::string> GivenAmong(const std::vector<std::string>& keys) const {
    if ((preset_option_ != nullptr && preset_option_->count() > 0) || !config_.empty()) return keys;
    std::vector<std::string> given;
    for (const std::string& key : keys) {
      bool set = (key == "mode" && mode_) || (key == "seed" && seed_);
      for (const std::string& s : sets_) set = set || s.rfind("train." + key + "=", 0) == 0;
      if (set) given.push_back(key);
    }
    return given;
  }

 private:
  std::string preset_;
  CLI::Option* preset_option_ = nullptr;
  std::string config_;
  std::vector<std::string> sets_;
  std::optional<std::string> mode_;
  std::optional<int> iterations_;
  std::optional<std::uint64_t> seed_;
  std::optional<int> threads_;
};

}  // namespace eogs::app
