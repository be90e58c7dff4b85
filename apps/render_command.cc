// `eogs render RUN_DIR --view NAME|nadir -o PREFIX`: a view of a trained run rendered with its
// appearance: PREFIX_image, PREFIX_altitude, PREFIX_shadow, PREFIX_opacity.
#include "command.h"
#include "commands.h"
#include "output_options.h"
#include "progress_printer.h"

#include "dsm/render_products.h"
#include "io/raster_io.h"
#include "train/trained_run.h"
#include "util/error.h"

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace eogs::app {
namespace {

namespace fs = std::filesystem;

class RenderCommand : public Command {
 public:
  const char* Name() const override { return "render"; }
  const char* Description() const override {
    return "Render a view of a trained run (training/test view or the nadir camera): shaded "
           "image, altitude, shadow factor, opacity";
  }

  void AddArgs(CLI::App& app) override {
    app.add_option("RUN_DIR", run_dir_, "Run folder written by 'eogs train'")->required();
    app.add_option("--view", view_, "View name of the scene manifest, or 'nadir'")->required();
    app.add_option("-o,--output", prefix_, "Output prefix: writes PREFIX_<product>.tif/.png")
        ->required();
    app.add_option("--what", what_, "Products, comma separated: image, altitude, shadow, opacity")
        ->delimiter(',')
        ->check(CLI::IsMember({"image", "altitude", "shadow", "opacity"}))
        ->default_str("image,altitude,shadow,opacity");
    app.add_option("--format,--of",
                   format_,
                   "GTiff: every product as Float32 GeoTIFF (georeferenced for nadir); PNG: "
                   "image, shadow and opacity as 8-bit PNG (0..1 -> 0..255), altitude stays "
                   "GeoTIFF")
        ->check(CLI::IsMember({"GTiff", "PNG"}))
        ->default_val("GTiff");
    raster_output_.AddCreationOptionsTo(app, "the GeoTIFF products");
    AddOverwriteFlag(app, &overwrite_);
  }

  int Run(const GlobalOptions& global) override {
    if (what_.empty()) what_ = {"image", "altitude", "shadow", "opacity"};
    std::vector<std::string> paths;
    for (const std::string& w : what_) paths.push_back(PathFor(w));
    const io::WriteGeoRasterOptions write_options =
        io::MakeWriteGeoRasterOptions("GTiff", raster_output_.creation_options, "--co");
    for (const std::string& p : paths) CheckOutputPath("render", "-o", p, overwrite_);
    if (!fs::is_directory(run_dir_) || !fs::exists(fs::path(run_dir_) / "model.ply")) {
      throw InputError(
          "render: no model.ply in the run folder; expected a finished 'eogs "
          "train' run (RUN_DIR=" +
          run_dir_ + ") [" + (fs::path(run_dir_) / "model.ply").string() + "]");
    }
    // Progress: loading the run 0–20 %, rendering 20–60 %, writing the products 60–100 %.
    ProgressPrinter printer(global.progress && !global.quiet);
    printer.Update(0.0);
    const train::TrainedRun run = train::LoadTrainedRun(run_dir_);
    printer.Update(0.2);
    const dsm::RenderedRunView view = dsm::RenderRunView(run, view_);
    printer.Update(0.6);
    for (std::size_t i = 0; i < what_.size(); ++i) {
      const io::GeoRaster raster = dsm::ProductRaster(view, what_[i]);
      if (UsesPng(what_[i])) {
        dsm::WritePng8Bit(paths[i], raster);
      } else {
        io::WriteGeoRaster(paths[i], raster, write_options);
      }
      printer.Update(0.6 + 0.4 * static_cast<double>(i + 1) / what_.size());
    }
    if (!global.quiet) {
      std::printf("rendered %s (%s, %s appearance) %dx%d\n",
                  view.view_name.c_str(),
                  view.split.c_str(),
                  view.appearance.c_str(),
                  view.render.opacity.width(),
                  view.render.opacity.height());
      for (const std::string& p : paths) std::printf("wrote %s\n", p.c_str());
    }
    return 0;
  }

 private:
  bool UsesPng(const std::string& what) const { return format_ == "PNG" && what != "altitude"; }
  std::string PathFor(const std::string& what) const {
    return prefix_ + "_" + what + (UsesPng(what) ? ".png" : ".tif");
  }

  std::string run_dir_;
  std::string view_;
  std::string prefix_;
  std::vector<std::string> what_;
  std::string format_ = "GTiff";
  RasterOutputOptions raster_output_;
  bool overwrite_ = false;
};

}  // namespace

std::unique_ptr<Command> MakeRenderCommand() { return std::make_unique<RenderCommand>(); }

}  // namespace eogs::app
