#include "workflow/run_pipeline.h"

#include "dsm/export_shifts.h"
#include "dsm/fused_products.h"
#include "dsm/render_products.h"
#include "eval/eval_report.h"
#include "io/raster_io.h"
#include "io/scene_manifest.h"
#include "train/trained_run.h"
#include "train/trainer.h"
#include "train/training_scene.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/version.h"
#include "workflow/run_state.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <utility>

namespace eogs::workflow {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr const char* kSceneFile = "scene.json";
constexpr const char* kTrainDir = "train";
constexpr const char* kDsmFile = "dsm.tif";  // TSDF DSM, the main product
constexpr const char* kNadirDsmFile = "dsm_nadir.tif";
constexpr const char* kMeshPlyFile = "mesh.ply";
constexpr const char* kMeshGlbFile = "mesh.glb";
constexpr const char* kOrthoFile = "ortho.tif";
constexpr const char* kEvalDir = "eval";
constexpr const char* kReportFile = "run_report.json";

// Share of the whole run's progress bar per stage.
constexpr double kPrepareShare = 0.05, kTrainShare = 0.75, kDsmShare = 0.07, kMeshShare = 0.06,
                 kOrthoShare = 0.02;

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool IsSceneManifestFile(const std::string& path) {
  if (fs::path(path).extension() != ".json" || !fs::is_regular_file(path)) return false;
  std::ifstream in(path);
  const json doc = json::parse(in, nullptr, /*allow_exceptions=*/false);
  return doc.is_object() && doc.contains("frame") && doc.contains("views") && doc.contains("nadir");
}

// A folder input becomes its research JSONs when it has any, else its rasters.
std::vector<std::string> ExpandInputs(const std::vector<std::string>& inputs) {
  if (inputs.size() != 1 || !fs::is_directory(inputs[0])) return inputs;
  std::vector<std::string> jsons, rasters;
  for (const auto& entry : fs::directory_iterator(inputs[0])) {
    if (!entry.is_regular_file()) continue;
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) {
      return static_cast<char>(std::tolower(c));
    });
    if (ext == ".json") jsons.push_back(entry.path().string());
    if (ext == ".tif" || ext == ".tiff" || ext == ".ntf" || ext == ".nitf") {
      rasters.push_back(entry.path().string());
    }
  }
  std::vector<std::string>& chosen = jsons.empty() ? rasters : jsons;
  if (chosen.empty()) {
    throw InputError(
        "run: the input folder holds no research JSON and no GeoTIFF/NITF raster; expected the "
        "views of one scene (IMAGES=" +
        inputs[0] + ") [" + inputs[0] + "]");
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

// What a stage's result depends on, as text (hashed by the state file).
std::string FileIdentity(const std::string& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  const auto time = fs::last_write_time(path, ec);
  return path + "|" + std::to_string(ec ? 0 : size) + "|" +
         std::to_string(ec ? 0 : time.time_since_epoch().count());
}

json PrepareOptionsJson(const pipeline::PrepareOptions& o) {
  json doc = {{"split_dir", o.split_dir},
              {"rpc_json_dir", o.rpc_json_dir},
              {"pointing_correction", static_cast<int>(o.pointing_correction)},
              {"height_bottom_margin_m", o.height_range.bottom_margin_m},
              {"height_top_margin_min_m", o.height_range.top_margin_min_m},
              {"height_top_margin_fraction", o.height_range.top_margin_fraction}};
  if (o.height_range_m) doc["height_range_m"] = {o.height_range_m->first, o.height_range_m->second};
  return doc;
}

class Runner {
 public:
  Runner(const RunOptions& options, const RunCallbacks& callbacks)
      : options_(options),
        callbacks_(callbacks),
        out_(options.output_dir),
        state_(RunState::Load((out_ / kRunStateFileName).string())) {}

  RunResult Run() {
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<std::string> inputs = ExpandInputs(options_.inputs);
    const bool from_manifest = inputs.size() == 1 && IsSceneManifestFile(inputs[0]);
    stage_count_ = options_.truth_path.empty() ? 5 : 6;

    const std::string scene_path = from_manifest ? inputs[0] : (out_ / kSceneFile).string();
    Prepare(inputs, from_manifest, scene_path);
    Train(scene_path);
    Dsm();
    Mesh();
    Ortho();
    if (!options_.truth_path.empty()) Evaluate();
    result_.wall_s = SecondsSince(t0);
    result_.report_path = (out_ / kReportFile).string();
    WriteReport();
    callbacks_.progress(1.0, "done");
    return result_;
  }

 private:
  // Starts stage `name`: decides from the state file whether it is up to date.
  bool Begin(const std::string& name, const std::string& fingerprint_text) {
    if (callbacks_.stage_started) callbacks_.stage_started(name, stage_index_, stage_count_);
    ++stage_index_;
    current_ = StageResult{};
    current_.name = name;
    fingerprint_ = Fingerprint(fingerprint_text + "|" + upstream_);
    upstream_ = fingerprint_;
    stage_t0_ = std::chrono::steady_clock::now();
    if (options_.force || redo_rest_) return true;
    const StageRecord* record = state_.Find(name);
    if (record != nullptr && record->done && record->fingerprint == fingerprint_ &&
        ProductsExist(record->products)) {
      current_.status = "skipped";
      current_.products = record->products;
      current_.detail = record->detail;
      return false;
    }
    return true;
  }

  void Finish(const std::string& status) {
    current_.status = status;
    current_.wall_s = SecondsSince(stage_t0_);
    if (status != "skipped") {
      redo_rest_ = true;  // later stages depend on this one's fresh products
      state_.Set(
          StageRecord{current_.name, fingerprint_, true, current_.products, current_.detail});
      state_.Save();
    }
    result_.stages.push_back(current_);
  }

  bool ProductsExist(const std::vector<Product>& products) const {
    for (const Product& p : products) {
      if (!fs::exists(out_ / p.path)) return false;
    }
    return true;
  }

  void Prepare(const std::vector<std::string>& inputs,
               bool from_manifest,
               const std::string& scene_path) {
    std::string identity = PrepareOptionsJson(options_.prepare).dump();
    for (const std::string& input : inputs) {
      identity += '|';
      identity += FileIdentity(input);
    }
    if (!Begin("prepare", identity)) {
      return Skipped(kPrepareShare);
    }
    if (from_manifest) {
      io::ReadSceneManifest(scene_path);  // validates it
      current_.products.push_back(
          {"scene_manifest", fs::absolute(scene_path).string(), "scene manifest given as input"});
      current_.detail = "input is a scene manifest";
      Finish("not_applicable");
      return;
    }
    pipeline::PrepareOptions prepare = options_.prepare;
    prepare.eogs_version = kVersion;
    pipeline::PrepareReport report;
    const io::SceneManifest manifest = pipeline::PrepareScene(
        inputs, prepare, util::SubProgress(callbacks_.progress, 0, kPrepareShare), &report);
    io::WriteSceneManifest(manifest, scene_path);
    current_.products.push_back(
        {"scene_manifest", kSceneFile, "scene manifest (frame, cameras, height range, split)"});
    char detail[160];
    std::snprintf(detail,
                  sizeof detail,
                  "%zu views, height range %.2f .. %.2f m (%s)",
                  manifest.views.size(),
                  manifest.height_range.min_m,
                  manifest.height_range.max_m,
                  manifest.height_range.method.c_str());
    current_.detail = detail;
    Finish("ran");
  }

  void Train(const std::string& scene_path) {
    const fs::path run_dir = out_ / kTrainDir;
    if (!Begin("train", train::TrainOptionsJson(options_.train))) return Skipped(kTrainShare);
    // A checkpoint from an interrupted run of the same fingerprint resumes; anything else in
    // the folder belongs to another configuration and is trained over.
    const StageRecord* started = state_.Find("train_started");
    const bool resume = !options_.force && started != nullptr &&
                        started->fingerprint == fingerprint_ &&
                        fs::exists(run_dir / "checkpoint.bin");
    if (!resume) {
      state_.Set(StageRecord{"train_started", fingerprint_, false, {}, ""});
      state_.Save();
    }
    train::TrainOptions train_options = options_.train;
    train_options.checkpoint_every = options_.checkpoint_every;
    const io::SceneManifest manifest = io::ReadSceneManifest(scene_path);
    const train::TrainingScene scene = train::LoadTrainingScene(manifest, train_options);
    train::TrainControl control;
    control.run_dir = run_dir.string();
    control.resume_from = resume ? run_dir.string() : "";
    control.scene_manifest = fs::absolute(scene_path).string();
    control.progress =
        util::SubProgress(callbacks_.progress, kPrepareShare, kPrepareShare + kTrainShare);
    const train::TrainReport report = train::Train(scene, train_options, control);
    current_.products = {
        {"trained_run", std::string(kTrainDir), "trained run folder"},
        {"gaussian_ply",
         std::string(kTrainDir) + "/model.ply",
         "Gaussian model, 3DGS PLY in UTM minus the offset in its header"},
        {"train_report", std::string(kTrainDir) + "/train_report.json", "training report"}};
    char detail[200];
    std::snprintf(detail,
                  sizeof detail,
                  "%d iterations (%d this run) in %.1f s, %llu Gaussians, photometric loss %.4f",
                  report.iterations,
                  report.iterations - report.start_iteration,
                  report.wall_time_s,
                  static_cast<unsigned long long>(report.num_final),
                  report.final_losses.photometric);
    current_.detail = detail;
    Finish(resume ? "resumed" : "ran");
  }

  // The TSDF DSM (METHOD §8, the main product) and the nadir DSM (§7.1) on the same grid.
  void Dsm() {
    json identity = {{"cell_size_m", options_.dsm.cell_size_m},
                     {"nadir_samples_per_cell", options_.dsm.nadir_samples_per_cell},
                     {"voxel_m", options_.dsm.fusion.tsdf.voxel_m},
                     {"priors", options_.dsm.fusion.tsdf.apply_priors}};
    if (options_.dsm.bounds_m) identity["bounds_m"] = *options_.dsm.bounds_m;
    const double begin = kPrepareShare + kTrainShare;
    if (!Begin("dsm", identity.dump())) return Skipped(kDsmShare);
    const train::TrainedRun& run = LoadedRun();
    current_.products.clear();
    std::string detail;
    // METHOD §6.7: a run trained with the flow correction fuses flow-shifted altitude maps.
    dsm::FusionOptions fusion = options_.dsm.fusion;
    dsm::ConfigureExportShifts(
        run, dsm::ExportShiftSourceFor("auto", run, "view shifts"), &fusion.views);
    for (const auto& [method, file] :
         {std::pair{"tsdf", kDsmFile}, std::pair{"nadir", kNadirDsmFile}}) {
      dsm::DsmOptions dsm_options = options_.dsm;
      dsm_options.method = method;
      dsm_options.fusion = fusion;
      const double from = std::string(method) == "tsdf" ? begin : begin + 0.8 * kDsmShare;
      const double to = std::string(method) == "tsdf" ? begin + 0.8 * kDsmShare : begin + kDsmShare;
      const dsm::DsmProduct product =
          dsm::MakeDsm(run, dsm_options, util::SubProgress(callbacks_.progress, from, to));
      dsm::WriteDsm(product, (out_ / file).string());
      const std::string what = std::string(method) == "tsdf"
                                   ? "TSDF DSM (fusion of the training views' altitude maps)"
                                   : "nadir DSM (nadir render of the model)";
      current_.products.push_back(
          {"dsm", file, what + ", Float32 COG, metres above the WGS 84 ellipsoid"});
      current_.products.push_back({"dsm_sidecar", std::string(file) + ".json", "DSM provenance"});
      if (product.confidence) {
        current_.products.push_back({"dsm_confidence",
                                     fs::path(dsm::ConfidencePathFor(file)).generic_string(),
                                     "fused weight per DSM cell"});
      }
      char line[160];
      std::snprintf(line,
                    sizeof line,
                    "%s%s %dx%d at %.3g m (EPSG:%d), %ld valid",
                    detail.empty() ? "" : "; ",
                    method,
                    product.grid.width,
                    product.grid.height,
                    product.grid.cell_size_m,
                    product.epsg,
                    product.num_valid_cells);
      detail += line;
    }
    current_.detail = detail;
    Finish("ran");
  }

  // The cleaned mesh of the fused surface, as binary PLY (UTM doubles) and glTF binary.
  void Mesh() {
    const dsm::MeshOptions mesh_options = MeshOptionsFor(options_.dsm.fusion);
    const json identity = {{"voxel_m", mesh_options.fusion.tsdf.voxel_m},
                           {"min_component_faces", mesh_options.fusion.cleanup.min_component_faces},
                           {"max_hole_area_m2", mesh_options.fusion.cleanup.max_hole_area_m2}};
    const double begin = kPrepareShare + kTrainShare + kDsmShare;
    if (!Begin("mesh", identity.dump())) return Skipped(kMeshShare);
    dsm::MeshOptions shifted = mesh_options;
    dsm::ConfigureExportShifts(LoadedRun(),
                               dsm::ExportShiftSourceFor("auto", LoadedRun(), "view shifts"),
                               &shifted.fusion.views);
    const dsm::MeshProduct product = dsm::MakeMesh(
        LoadedRun(), shifted, util::SubProgress(callbacks_.progress, begin, begin + kMeshShare));
    current_.products.clear();
    for (const char* file : {kMeshPlyFile, kMeshGlbFile}) {
      dsm::WriteMesh(product, (out_ / file).string());
      current_.products.push_back({std::string("mesh_") + dsm::MeshFormatForPath(file),
                                   file,
                                   std::string("cleaned surface mesh (") +
                                       (std::string(file) == kMeshPlyFile
                                            ? "binary PLY, UTM double coordinates"
                                            : "glTF binary, relative to the UTM origin in its "
                                              "sidecar") +
                                       ")"});
      current_.products.push_back(
          {"mesh_sidecar", std::string(file) + ".json", "mesh origin, EPSG and cleanup report"});
    }
    const mesh::MeshCleanupReport& c = product.fusion.cleanup;
    current_.detail = std::to_string(c.output_faces) + " faces, " +
                      std::to_string(c.components_removed) + " floating components removed, " +
                      std::to_string(c.holes_before.count) + " -> " +
                      std::to_string(c.holes_after.count) + " holes";
    Finish("ran");
  }

  static dsm::MeshOptions MeshOptionsFor(const dsm::FusionOptions& fusion) {
    dsm::MeshOptions o;
    o.fusion = fusion;
    return o;
  }

  void Ortho() {
    if (!Begin("ortho", "nadir image on the DSM grid, bilinear")) return Skipped(kOrthoShare);
    const train::TrainedRun& run = LoadedRun();
    const dsm::RenderedRunView view = dsm::RenderRunView(run, dsm::kNadirViewName);
    const io::GeoRaster image = dsm::ProductRaster(view, "image");
    const io::GeoRaster dsm_raster = io::ReadGeoRaster((out_ / kDsmFile).string());
    io::GeoRaster ortho = io::WarpToGrid(image, io::GridOf(dsm_raster), io::Resampling::kBilinear);
    ortho.band_descriptions = image.band_descriptions;
    ortho.band_units = image.band_units;
    ortho.metadata = image.metadata;
    ortho.metadata["EOGS_PRODUCT"] = "orthophoto: nadir render of the trained model (values 0..1)";
    io::WriteGeoRaster((out_ / kOrthoFile).string(), ortho);
    current_.products = {{"orthophoto",
                          kOrthoFile,
                          "nadir colour render on the DSM grid, Float32 reflectance 0..1"}};
    current_.detail = std::to_string(ortho.width()) + "x" + std::to_string(ortho.height()) +
                      " cells, " + std::to_string(ortho.bands()) + " bands";
    Finish("ran");
    callbacks_.progress(kPrepareShare + kTrainShare + kDsmShare + kMeshShare + kOrthoShare,
                        "ortho");
  }

  void Evaluate() {
    json identity = {
        {"truth", FileIdentity(options_.truth_path)},
        {"cls",
         options_.classification_path.empty() ? "" : FileIdentity(options_.classification_path)},
        {"mask", options_.mask_path.empty() ? "" : FileIdentity(options_.mask_path)},
        {"truth_crs", options_.truth_crs},
        {"register", options_.eval.register_dsm},
        {"water_classes", options_.eval.water_classes}};
    if (!Begin("eval", identity.dump())) {
      // The scores of a skipped evaluation come back from its report files.
      for (const Product& p : current_.products) {
        if (p.kind == "eval_report") ReadScore(p.path);
      }
      return Skipped(0);
    }
    fs::create_directories(out_ / kEvalDir);
    current_.products.clear();
    std::string detail;
    for (const char* dsm_file : {kDsmFile, kNadirDsmFile}) {
      eval::EvalInputs inputs;
      inputs.prediction_path = (out_ / dsm_file).string();
      inputs.truth_path = options_.truth_path;
      inputs.classification_path = options_.classification_path;
      inputs.mask_path = options_.mask_path;
      inputs.truth_crs = options_.truth_crs;
      if (inputs.truth_crs.empty() && io::ReadGeoRaster(options_.truth_path).crs_wkt.empty()) {
        inputs.truth_crs = "EPSG:" + std::to_string(LoadedRun().manifest->frame.epsg);
      }
      const eval::EvalReport report = eval::EvaluateDsm(inputs, options_.eval);
      const std::string stem = fs::path(dsm_file).stem().string();
      const std::string report_file = std::string(kEvalDir) + "/" + stem + "_report.json";
      const std::string error_file = std::string(kEvalDir) + "/" + stem + "_error.tif";
      eval::WriteEvalReport((out_ / report_file).string(), report);
      io::WriteGeoRaster((out_ / error_file).string(), eval::ErrorMapRaster(report));
      current_.products.push_back(
          {"eval_report", report_file, "accuracy report of " + std::string(dsm_file)});
      current_.products.push_back(
          {"error_map",
           error_file,
           "signed error of " + std::string(dsm_file) + " (registered DSM - truth), metres"});
      const eval::DsmScore& headline = report.headline();
      result_.scores.push_back({dsm_file,
                                headline.errors.mae_m,
                                headline.errors.rmse_m,
                                headline.errors.nmad_m,
                                headline.completeness,
                                headline.name});
      char line[160];
      std::snprintf(line,
                    sizeof line,
                    "%s%s: MAE %.3f m, RMSE %.3f m, completeness %.4f (%s)",
                    detail.empty() ? "" : "; ",
                    dsm_file,
                    headline.errors.mae_m,
                    headline.errors.rmse_m,
                    headline.completeness,
                    headline.name.c_str());
      detail += line;
    }
    current_.detail = detail;
    Finish("ran");
  }

  void ReadScore(const std::string& report_file) {
    std::ifstream in(out_ / report_file);
    const json doc = json::parse(in, nullptr, false);
    if (!doc.is_object() || !doc.contains("headline") || !doc.contains("scores")) return;
    const std::string name = doc["headline"].get<std::string>();
    if (!doc["scores"].contains(name)) return;
    const json& score = doc["scores"][name];
    const json& metrics = score["metrics"];
    auto number = [](const json& v) { return v.is_number() ? v.get<double>() : 0.0; };
    const std::string dsm_file =
        doc.contains("prediction") && doc["prediction"].contains("path")
            ? fs::path(doc["prediction"]["path"].get<std::string>()).filename().string()
            : std::string(kDsmFile);
    result_.scores.push_back({dsm_file,
                              number(metrics["mae_m"]),
                              number(metrics["rmse_m"]),
                              number(metrics["nmad_m"]),
                              number(score["completeness"]),
                              name});
  }

  void Skipped(double share) {
    Finish("skipped");
    progress_done_ += share;
    callbacks_.progress(std::min(1.0, progress_done_), current_.name + " up to date");
  }

  const train::TrainedRun& LoadedRun() {
    if (!run_) run_ = train::LoadTrainedRun((out_ / kTrainDir).string());
    return *run_;
  }

  void WriteReport() const {
    json stages = json::array();
    json products = json::array();
    for (const StageResult& s : result_.stages) {
      json stage_products = json::array();
      for (const Product& p : s.products) {
        const json entry = {
            {"stage", s.name}, {"kind", p.kind}, {"path", p.path}, {"description", p.description}};
        stage_products.push_back(entry);
        products.push_back(entry);
      }
      stages.push_back({{"name", s.name},
                        {"status", s.status},
                        {"wall_s", s.wall_s},
                        {"detail", s.detail},
                        {"products", stage_products}});
    }
    json scores = json::array();
    for (const DsmScoreSummary& s : result_.scores) {
      scores.push_back({{"dsm", s.dsm},
                        {"mae_m", s.mae_m},
                        {"rmse_m", s.rmse_m},
                        {"nmad_m", s.nmad_m},
                        {"completeness", s.completeness},
                        {"mask", s.mask}});
    }
    json inputs = json::array();
    for (const std::string& input : options_.inputs) inputs.push_back(input);
    const std::time_t now = std::time(nullptr);
    char created[32];
    std::strftime(created, sizeof created, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    const json doc = {{"schema_version", kRunReportSchemaVersion},
                      {"eogs_version", kVersion},
                      {"git_sha", kGitSha},
                      {"created_utc", created},
                      {"inputs", inputs},
                      {"output_dir", fs::absolute(out_).string()},
                      {"preset", options_.preset},
                      {"wall_s", result_.wall_s},
                      {"stages", stages},
                      {"products", products},
                      {"scores", scores}};
    util::WriteFileAtomically((out_ / kReportFile).string(), doc.dump(2) + "\n");
  }

  const RunOptions& options_;
  const RunCallbacks& callbacks_;
  fs::path out_;
  RunState state_;
  RunResult result_;
  StageResult current_;
  std::string fingerprint_;
  std::string upstream_;  // fingerprint of the previous stage: a stage depends on all before it
  bool redo_rest_ = false;
  int stage_index_ = 0;
  int stage_count_ = 0;
  double progress_done_ = 0;
  std::chrono::steady_clock::time_point stage_t0_;
  std::optional<train::TrainedRun> run_;
};

}  // namespace

void RunOptions::Check() const {
  if (inputs.empty()) {
    throw ConfigError(
        "run: no input; expected images, research JSONs, a scene manifest or a "
        "folder (IMAGES)");
  }
  if (output_dir.empty()) throw ConfigError("run: no output folder; expected -o OUT");
  if (checkpoint_every < 0) {
    throw ConfigError("run: negative checkpoint interval; expected >= 0 (--checkpoint-every=" +
                      std::to_string(checkpoint_every) + ")");
  }
  if (truth_path.empty() && (!classification_path.empty() || !mask_path.empty())) {
    throw ConfigError("run: --cls and --mask need a truth DSM; expected --truth TRUTH.tif");
  }
  dsm.Check();
}

RunResult RunPipeline(const RunOptions& options, const RunCallbacks& callbacks) {
  options.Check();
  const fs::path out(options.output_dir);
  if (fs::exists(out) && !fs::is_directory(out)) {
    throw ConfigError("run: the output exists and is not a folder; expected a folder (-o=" +
                      options.output_dir + ")");
  }
  fs::create_directories(out);
  RunCallbacks effective = callbacks;
  if (!effective.progress) effective.progress = util::NoProgress();
  return Runner(options, effective).Run();
}

}  // namespace eogs::workflow
