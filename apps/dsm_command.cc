// `eogs dsm RUN_DIR -o dsm.tif [--method nadir|tsdf|mesh]`: the DSM of a trained run (nadir
// render -> UTM points -> 3 × 3 mean grid, METHOD §7.1; or the TSDF fusion of the training views,
// METHOD §8, sampled as the column zero crossing or from the cleaned mesh) as a Float32 COG
// GeoTIFF with a JSON provenance sidecar (and, for tsdf/mesh, a confidence GeoTIFF).
#include "command.h"
#include "commands.h"
#include "fusion_args.h"
#include "fusion_report.h"
#include "output_options.h"
#include "progress_printer.h"
#include "run_folder.h"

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
    return "DSM GeoTIFF of a trained run (nadir render, or TSDF fusion of the training views; "
           "heights above the WGS 84 ellipsoid) with a JSON provenance sidecar";
  }

  void AddArgs(CLI::App& app) override {
    app.add_option("RUN_DIR", run_dir_, "Run folder written by 'eogs train'")->required();
    app.add_option("-o,--output", output_, "Output DSM GeoTIFF (FILE; sidecar FILE.json)")
        ->required();
    app.add_option("--method",
                   options_.method,
                   "DSM method: nadir (nadir render, METHOD 7.1), tsdf (zero crossing of the "
                   "fused TSDF, METHOD 8) or mesh (highest surface of the cleaned TSDF mesh); "
                   "tsdf and mesh also write FILE_confidence.tif (fused weight per cell)")
        ->default_val("nadir");
    app.add_option("--cell-size,--tr", options_.cell_size_m, "Cell size, metres (as gdalwarp -tr)")
        ->default_val(0.5);
    app.add_option("--bounds,--te",
                   bounds_,
                   "Output extent in the scene's UTM zone, gdalwarp -te order: XMIN YMIN XMAX "
                   "YMAX (metres; the grid's top-left corner is XMIN YMAX; default: the extent "
                   "of the nadir points, origin on a multiple of the cell)")
        ->expected(4);
    app.add_option("--nadir-samples",
                   options_.nadir_samples_per_cell,
                   "Method nadir: nadir render pixels per DSM cell along each axis, at least "
                   "(the render is refined to that, never coarser than the scene's nadir "
                   "raster); 0 = the scene's nadir raster as is (METHOD 7.1: the first image's "
                   "size)")
        ->default_val(2.0);
    raster_output_.AddTo(app, "the DSM");
    AddOverwriteFlag(app, &overwrite_);
    fusion_args_.Add(app, true);
  }

  int Run(const GlobalOptions& global) override {
    if (!bounds_.empty()) options_.bounds_m = {bounds_[0], bounds_[1], bounds_[2], bounds_[3]};
    options_.Check();
    const io::WriteGeoRasterOptions write_options = raster_output_.WriteOptions();
    const bool fused = options_.method != "nadir";
    std::vector<std::string> outputs = {output_, output_ + ".json"};
    if (fused) outputs.push_back(dsm::ConfidencePathFor(output_));
    CheckOutputs("dsm", output_, outputs, overwrite_);
    RequireRunFolder("dsm", run_dir_);
    if (fused) options_.fusion = fusion_args_.Resolve();
    ProgressPrinter printer(global.progress && !global.quiet);
    const train::TrainedRun run = train::LoadTrainedRun(run_dir_);
    if (fused) fusion_args_.ApplyShiftSource(run, &options_.fusion);
    const dsm::DsmProduct product = dsm::MakeDsm(run, options_, printer.Callback());
    dsm::WriteDsm(product, output_, write_options);
    if (!global.quiet) {
      std::printf(
          "DSM (%s) %dx%d at %.3g m (EPSG:%d), %ld of %ld cells valid\n"
          "wrote %s and %s.json\n",
          options_.method.c_str(),
          product.grid.width,
          product.grid.height,
          product.grid.cell_size_m,
          product.epsg,
          product.num_valid_cells,
          static_cast<long>(product.grid.width) * product.grid.height,
          output_.c_str(),
          output_.c_str());
      if (product.confidence) {
        std::printf("wrote %s (confidence)\n", dsm::ConfidencePathFor(output_).c_str());
      }
      if (product.fusion) PrintFusion(*product.fusion);
    }
    return 0;
  }

 private:
  std::string run_dir_;
  std::string output_;
  dsm::DsmOptions options_;
  std::vector<double> bounds_;
  RasterOutputOptions raster_output_;
  bool overwrite_ = false;
  FusionArgs fusion_args_;
};

}  // namespace

std::unique_ptr<Command> MakeDsmCommand() { return std::make_unique<DsmCommand>(); }

}  // namespace eogs::app
