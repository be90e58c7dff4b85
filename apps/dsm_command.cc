// `eogs dsm RUN_DIR -o dsm.tif`: the DSM of a trained run (nadir render -> UTM points -> 3 × 3
// mean grid, METHOD §7.1) as a Float32 COG GeoTIFF with a JSON provenance sidecar.
#include "command.h"
#include "commands.h"
#include "output_options.h"
#include "progress_printer.h"

#include "dsm/dsm_product.h"
#include "train/trained_run.h"
#include "util/error.h"

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace eogs::app {
namespace {

namespace fs = std::filesystem;

class DsmCommand : public Command {
 public:
  const char* Name() const override { return "dsm"; }
  const char* Description() const override {
    return "DSM GeoTIFF of a trained run (nadir render, 3x3 mean grid; heights above the WGS 84 "
           "ellipsoid) with a JSON provenance sidecar";
  }

  void AddArgs(CLI::App& app) override {
    app.add_option("RUN_DIR", run_dir_, "Run folder written by 'eogs train'")->required();
    app.add_option("-o,--output", output_, "Output DSM GeoTIFF (FILE; sidecar FILE.json)")
        ->required();
    app.add_option("--method", options_.method, "DSM method: nadir (nadir render, METHOD 7.1)")
        ->default_val("nadir");
    app.add_option("--cell-size,--tr", options_.cell_size_m, "Cell size, metres (as gdalwarp -tr)")
        ->default_val(0.5);
    app.add_option("--bounds,--te",
                   bounds_,
                   "Output extent in the scene's UTM zone, gdalwarp -te order: XMIN YMIN XMAX "
                   "YMAX (metres; the grid's top-left corner is XMIN YMAX; default: the extent "
                   "of the nadir points, origin on a multiple of the cell)")
        ->expected(4);
    raster_output_.AddTo(app, "the DSM");
    AddOverwriteFlag(app, &overwrite_);
  }

  int Run(const GlobalOptions& global) override {
    if (!bounds_.empty()) options_.bounds_m = {bounds_[0], bounds_[1], bounds_[2], bounds_[3]};
    options_.Check();
    const io::WriteGeoRasterOptions write_options = raster_output_.WriteOptions();
    CheckOutputs();
    if (!fs::is_directory(run_dir_)) {
      throw InputError(
          "dsm: run folder not found; expected the output folder of 'eogs train' "
          "(RUN_DIR=" +
          run_dir_ + ") [" + run_dir_ + "]");
    }
    for (const char* file : {"train_report.json", "model.ply", "cameras.json"}) {
      const fs::path path = fs::path(run_dir_) / file;
      if (!fs::exists(path)) {
        throw InputError(std::string("dsm: the run folder has no ") + file +
                         "; expected a finished 'eogs train' run (RUN_DIR=" + run_dir_ + ") [" +
                         path.string() + "]");
      }
    }
    ProgressPrinter printer(global.progress && !global.quiet);
    const train::TrainedRun run = train::LoadTrainedRun(run_dir_);
    const dsm::DsmProduct product = dsm::MakeDsm(run, options_, printer.Callback());
    dsm::WriteDsm(product, output_, write_options);
    if (!global.quiet) {
      std::printf(
          "DSM %dx%d at %.3g m (EPSG:%d), %ld of %ld cells valid; %ld nadir points\n"
          "wrote %s and %s.json\n",
          product.grid.width,
          product.grid.height,
          product.grid.cell_size_m,
          product.epsg,
          product.num_valid_cells,
          static_cast<long>(product.grid.width) * product.grid.height,
          product.num_points,
          output_.c_str(),
          output_.c_str());
    }
    return 0;
  }

 private:
  // Fails before any work when an output exists (without --overwrite) or its folder is missing.
  void CheckOutputs() const {
    const fs::path folder = fs::path(output_).parent_path();
    if (!folder.empty() && !fs::is_directory(folder)) {
      throw ConfigError(
          "dsm: the folder '" + folder.string() +
          "' of the output does not exist; expected an existing folder (-o=" + output_ + ")");
    }
    if (overwrite_) return;
    for (const std::string& path : {output_, output_ + ".json"}) {
      if (fs::exists(path)) {
        throw ConfigError("dsm: output exists; use --overwrite to replace it (-o=" + output_ +
                          ") [" + path + "]");
      }
    }
  }

  std::string run_dir_;
  std::string output_;
  dsm::DsmOptions options_;
  std::vector<double> bounds_;
  RasterOutputOptions raster_output_;
  bool overwrite_ = false;
};

}  // namespace

std::unique_ptr<Command> MakeDsmCommand() { return std::make_unique<DsmCommand>(); }

}  // namespace eogs::app
