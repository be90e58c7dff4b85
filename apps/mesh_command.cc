// `eogs mesh RUN_DIR -o mesh.ply|mesh.glb`: the surface of a trained run (TSDF fusion of the
// training views' altitude maps, METHOD §8; marching cubes; CGAL cleanup and hole filling) as a
// georeferenced binary PLY (double UTM vertices) or glTF binary (float vertices about a UTM
// origin), with a JSON sidecar (EPSG, origin, axes, provenance, cleanup report).
#include "command.h"
#include "commands.h"
#include "fusion_args.h"
#include "fusion_report.h"
#include "progress_printer.h"
#include "run_folder.h"

#include "dsm/fused_products.h"
#include "train/trained_run.h"

#include <cstdio>
#include <string>

namespace eogs::app {
namespace {

class MeshCommand : public Command {
 public:
  const char* Name() const override { return "mesh"; }
  const char* Description() const override {
    return "Mesh of a trained run (TSDF fusion, marching cubes, CGAL cleanup and hole filling) "
           "as georeferenced PLY or glTF binary with a JSON sidecar";
  }

  void AddArgs(CLI::App& app) override {
    app.add_option("RUN_DIR", run_dir_, "Run folder written by 'eogs train'")->required();
    app.add_option("-o,--output",
                   output_,
                   "Output mesh: FILE.ply (UTM doubles) or FILE.glb (relative to the UTM origin "
                   "in asset.extras); sidecar FILE.json")
        ->required();
    app.add_flag("--no-colour", no_colour_, "Do not colour the vertices from the model");
    app.add_flag("--overwrite", overwrite_, "Replace an existing output");
    fusion_args_.Add(app, true);
  }

  int Run(const GlobalOptions& global) override {
    const std::string format = dsm::MeshFormatForPath(output_);
    CheckOutputs("mesh", output_, {output_, output_ + ".json"}, overwrite_);
    RequireRunFolder("mesh", run_dir_);
    dsm::MeshOptions options;
    options.fusion = fusion_args_.Resolve();
    options.colour = !no_colour_;
    options.Check();
    ProgressPrinter printer(global.progress && !global.quiet);
    const train::TrainedRun run = train::LoadTrainedRun(run_dir_);
    fusion_args_.ApplyShiftSource(run, &options.fusion);
    const dsm::MeshProduct product = dsm::MakeMesh(run, options, printer.Callback());
    dsm::WriteMesh(product, output_);
    if (!global.quiet) {
      PrintFusion(product.fusion);
      std::printf("mesh: %d vertices, %d faces, %.1f m2 (EPSG:%d, %s)\nwrote %s and %s.json\n",
                  product.mesh.mesh.num_vertices(),
                  product.mesh.mesh.num_faces(),
                  mesh::SurfaceArea(product.mesh.mesh),
                  product.mesh.epsg,
                  format.c_str(),
                  output_.c_str(),
                  output_.c_str());
    }
    return 0;
  }

 private:
  std::string run_dir_;
  std::string output_;
  bool no_colour_ = false;
  bool overwrite_ = false;
  FusionArgs fusion_args_;
};

}  // namespace

std::unique_ptr<Command> MakeMeshCommand() { return std::make_unique<MeshCommand>(); }

}  // namespace eogs::app
