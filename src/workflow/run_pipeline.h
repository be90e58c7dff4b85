// `eogs run`: the main job, as a sequence of stages writing into one output folder OUT.
// - prepare: OUT/scene.json, the scene manifest (not applicable when the input is one).
// - train: OUT/train/, the trained run (checkpointed; resumes when interrupted).
// - dsm: OUT/dsm.tif, the TSDF DSM (METHOD §8; + .json sidecar, _confidence.tif), and
//   OUT/dsm_nadir.tif, the nadir DSM (§7.1), on the same grid.
// - mesh: OUT/mesh.ply and OUT/mesh.glb (+ .json sidecars), the CGAL-cleaned fused surface.
// - ortho: OUT/ortho.tif, the nadir colour render on the DSM grid.
// - eval (with a truth DSM): OUT/eval/<dsm>_report.json and <dsm>_error.tif for both DSMs.
// Resumable: OUT/run_state.json records, per stage, a fingerprint of what the stage depends on
// (its options, its inputs' paths, sizes and modification times, and the earlier stages) and the
// products it wrote. A stage whose record matches and whose products all exist is skipped; any
// other stage, and every stage after it, runs again. An interrupted training resumes from
// OUT/train/checkpoint.bin when its fingerprint matches. The run report OUT/run_report.json
// (schemas/run_report.schema.json) lists every product.
#pragma once

#include "dsm/dsm_product.h"
#include "eval/dsm_evaluation.h"
#include "pipeline/prepare.h"
#include "train/train_options.h"
#include "util/progress.h"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace eogs::workflow {

inline constexpr const char* kRunReportSchemaVersion = "1.0";

struct RunOptions {
  // Rasters with RPCs or research-layout JSONs (as `eogs prepare` takes), or a single scene
  // manifest written by `eogs prepare` (then the prepare stage is skipped), or one folder holding
  // either (its *.json research files, else its rasters).
  std::vector<std::string> inputs;
  std::string output_dir;
  pipeline::PrepareOptions prepare;
  train::TrainOptions train;   // effective options (preset, config and overrides applied)
  std::string preset;          // recorded in the report
  int checkpoint_every = 500;  // training checkpoint interval, iterations (0 = none)
  dsm::DsmOptions dsm;
  // Evaluation, when truth_path is set (the DFC2019 layout is understood: a <truth stem>.txt
  // georeference sidecar; a truth without a CRS is taken in the scene's UTM zone).
  std::string truth_path;
  std::string classification_path;
  std::string mask_path;
  std::string truth_crs;
  eval::EvalOptions eval;
  bool force = false;  // redo every stage

  // Throws ConfigError naming the option.
  void Check() const;
};

struct Product {
  std::string kind;         // "scene_manifest", "trained_run", "dsm", "dsm_sidecar", ...
  std::string path;         // relative to the output folder
  std::string description;  // one line for people
};

struct StageResult {
  std::string name;    // prepare, train, dsm, mesh, ortho, eval
  std::string status;  // "ran", "resumed", "skipped" (up to date), "not_applicable"
  double wall_s = 0;
  std::vector<Product> products;
  std::string detail;  // one line: what the stage found (iterations, cells, MAE...)
};

struct DsmScoreSummary {
  std::string dsm;  // product path relative to OUT
  double mae_m = 0;
  double rmse_m = 0;
  double nmad_m = 0;
  double completeness = 0;
  std::string mask;  // "with_mask" or "without_mask"
};

struct RunResult {
  std::vector<StageResult> stages;
  std::vector<DsmScoreSummary> scores;  // one per evaluated DSM (empty without a truth)
  std::string report_path;              // OUT/run_report.json
  double wall_s = 0;
};

struct RunCallbacks {
  // Called when a stage starts (index from 0, count of stages).
  std::function<void(const std::string& stage, int index, int count)> stage_started;
  util::ProgressFn progress = util::NoProgress();  // over the whole run
};

// Runs (or resumes) every stage. Throws what the stages throw (InputError / ConfigError for bad
// inputs or options, naming the file and field), and ConfigError when OUT exists and is not a
// folder. Products are written atomically, so an interruption leaves complete files only.
RunResult RunPipeline(const RunOptions& options, const RunCallbacks& callbacks = {});

}  // namespace eogs::workflow
