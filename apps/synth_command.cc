// `eogs synth`: writes a synthetic WorldView-3-like scene with exact truth (synth/
// synthetic_dataset.h lists the files) for the quickstart and for known-answer tests.
#include "command.h"
#include "commands.h"
#include "output_options.h"
#include "progress_printer.h"

#include "synth/synthetic_dataset.h"
#include "util/parallel.h"

#include <cstdio>
#include <string>

namespace eogs::app {
namespace {

class SynthCommand : public Command {
 public:
  const char* Name() const override { return "synth"; }
  const char* Description() const override {
    return "Write a synthetic WorldView-3-like scene (NITF + RPC00B, sun angles, truth DSM) with "
           "exact truth";
  }
  void AddArgs(CLI::App& app) override {
    app.add_option("-o,--output",
                   output_,
                   "Output folder (created; an existing non-empty one needs --overwrite)")
        ->required();
    AddOverwriteFlag(app, &overwrite_);
    app.add_option("--size-m", options_.scene.size_m, "Side of the square scene, metres [32, 1024]")
        ->capture_default_str();
    app.add_option(
           "--gsd", options_.gsd_m, "Image GSD perpendicular to the line of sight, metres (0, 5]")
        ->capture_default_str();
    app.add_option("--building-cover",
                   options_.scene.building_cover,
                   "Fraction of the area under buildings the generator aims for [0, 0.6]")
        ->capture_default_str();
    app.add_option("--max-building-height",
                   options_.scene.max_building_height_m,
                   "Tallest building above its ground, metres [5, 200]")
        ->capture_default_str();
    app.add_option("--views", options_.num_views, "Number of dates / views [1, 99]")
        ->capture_default_str();
    app.add_option("--seed", options_.seed, "Random seed (same seed, same bytes)")
        ->capture_default_str();
    app.add_option("--pointing-error-px",
                   options_.pointing_error_px,
                   "Per-view image shift against the RPC, uniform in [-p, p] px per axis (first "
                   "training view: none) [0, 50]")
        ->capture_default_str();
    app.add_option("--truth-gsd", options_.truth_gsd_m, "Truth DSM cell, metres (divides --size-m)")
        ->capture_default_str();
    app.add_option("--supersampling", options_.supersampling, "Rays per pixel per axis [1, 8]")
        ->capture_default_str();
    app.add_flag("--rgb", options_.rgb, "Also write 3-band 11-bit RGB NITFs at the same GSD");
    app.add_flag("--geotiff", options_.geotiff, "Also write GeoTIFFs with RPC tags (+ .IMD)");
    app.add_option("--threads", threads_, "Worker threads (0 = all)")->capture_default_str();
  }
  int Run(const GlobalOptions& global) override {
    CheckOutputFolder("synth", "-o", output_, overwrite_);
    const util::ThreadLimit limit(threads_);
    ProgressPrinter printer(global.progress);
    const synth::SyntheticDataset dataset =
        synth::GenerateSyntheticDataset(options_, printer.Callback());
    synth::WriteSyntheticDataset(dataset, output_);
    printer.Update(1.0);
    if (!global.quiet) {
      double worst = 0;
      for (const auto& v : dataset.views) worst = std::max(worst, v.rpc_fit.check_max_px);
      std::fprintf(stderr,
                   "synth: %zu views, %d buildings, %d trees, RPC check residual max %.2g px, %.2f "
                   "s -> %s\n",
                   dataset.views.size(),
                   dataset.scene.num_buildings,
                   dataset.scene.num_trees,
                   worst,
                   dataset.generate_seconds,
                   output_.c_str());
    }
    return 0;
  }

 private:
  synth::SynthOptions options_;
  std::string output_;
  int threads_ = 0;
  bool overwrite_ = false;
};

}  // namespace

std::unique_ptr<Command> MakeSynthCommand() { return std::make_unique<SynthCommand>(); }

}  // namespace eogs::app
