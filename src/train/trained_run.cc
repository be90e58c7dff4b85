#include "train/trained_run.h"

#include "splat/rasterizer.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/version.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace eogs::train {
namespace {

using Json = nlohmann::json;
namespace fs = std::filesystem;

constexpr const char* kRunSchemaVersion = "1.0";
const char* const kPlyProperties[] = {"x",
                                      "y",
                                      "z",
                                      "nx",
                                      "ny",
                                      "nz",
                                      "f_dc_0",
                                      "f_dc_1",
                                      "f_dc_2",
                                      "opacity",
                                      "scale_0",
                                      "scale_1",
                                      "scale_2",
                                      "rot_0",
                                      "rot_1",
                                      "rot_2",
                                      "rot_3"};
constexpr int kPlyFloats = 17;

Json Vec3Json(const Eigen::Vector3d& v) { return Json::array({v[0], v[1], v[2]}); }

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("train: cannot open '" + path + "'");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

Json ReadJson(const std::string& path) {
  const Json j = Json::parse(ReadText(path), nullptr, false);
  if (j.is_discarded()) throw InputError("train: malformed JSON [" + path + "]");
  return j;
}

// j[key] or an InputError naming the key and the file.
const Json& Field(const Json& j, const char* key, const std::string& path) {
  if (!j.is_object() || !j.contains(key))
    throw InputError(std::string("train: missing key '") + key + "' [" + path + "]");
  return j[key];
}

Json AppearanceJson(const ViewAppearance& a) {
  return Json{{"colour_matrix", a.colour_matrix},
              {"colour_bias", a.colour_bias},
              {"in_shadow", a.in_shadow}};
}

ViewAppearance AppearanceFromJson(const Json& j, int dim, const std::string& path) {
  ViewAppearance a;
  a.dim = dim;
  try {
    a.colour_matrix = Field(j, "colour_matrix", path).get<std::vector<double>>();
    a.colour_bias = Field(j, "colour_bias", path).get<std::vector<double>>();
    a.in_shadow = Field(j, "in_shadow", path).get<std::vector<double>>();
  } catch (const Json::exception& e) {
    throw InputError("train: malformed appearance (" + std::string(e.what()) + ") [" + path + "]");
  }
  if (a.colour_matrix.size() != static_cast<std::size_t>(dim * dim) ||
      a.colour_bias.size() != static_cast<std::size_t>(dim) ||
      a.in_shadow.size() != static_cast<std::size_t>(dim))
    throw InputError("train: appearance sizes do not match feature_dim " + std::to_string(dim) +
                     " [" + path + "]");
  return a;
}

}  // namespace

void WriteGaussianPly(const splat::GaussianModel& model,
                      double scale_m,
                      const Eigen::Vector3d& center_utm,
                      int epsg,
                      const std::string& path) {
  const std::size_t n = model.size();
  const int d = model.feature_dim;
  std::ostringstream header;
  header.precision(17);
  header << "ply\nformat binary_little_endian 1.0\n"
         << "comment eogs 3D Gaussian splatting model (3DGS layout, SH degree 0)\n"
         << "comment positions are UTM metres minus utm_offset_m; heights are WGS 84 "
            "ellipsoidal metres\n"
         << "comment utm_offset_m " << center_utm[0] << " " << center_utm[1] << " " << center_utm[2]
         << "\n"
         << "comment epsg " << epsg << "\n"
         << "comment scene_scale_m " << scale_m << "\n"
         << "comment feature_dim " << d << "\n"
         << "element vertex " << n << "\n";
  for (const char* p : kPlyProperties) header << "property float " << p << "\n";
  header << "end_header\n";
  std::string out = header.str();
  std::vector<float> row(kPlyFloats);
  const float log_s = static_cast<float>(std::log(scale_m));
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) row[a] = static_cast<float>(model.means[3 * i + a] * scale_m);
    row[3] = row[4] = row[5] = 0;
    for (int c = 0; c < 3; ++c) row[6 + c] = model.features[i * d + (d == 1 ? 0 : c)];
    row[9] = model.opacity_logits[i];
    for (int a = 0; a < 3; ++a) row[10 + a] = model.log_scales[3 * i + a] + log_s;
    for (int a = 0; a < 4; ++a) row[13 + a] = model.quats[4 * i + a];
    out.append(reinterpret_cast<const char*>(row.data()), kPlyFloats * sizeof(float));
  }
  util::WriteFileAtomically(path, out);
}

splat::GaussianModel ReadGaussianPly(const std::string& path, double scale_m) {
  const std::string data = ReadText(path);
  const std::size_t end = data.find("end_header\n");
  if (data.rfind("ply\n", 0) != 0 || end == std::string::npos)
    throw InputError("train: not a PLY file [" + path + "]");
  std::istringstream header(data.substr(0, end));
  std::string line;
  std::size_t n = 0;
  int d = 3;
  std::vector<std::string> properties;
  while (std::getline(header, line)) {
    std::istringstream words(line);
    std::string w0, w1, w2;
    words >> w0 >> w1 >> w2;
    if (w0 == "format" && w1 != "binary_little_endian")
      throw InputError("train: PLY format '" + w1 +
                       "' unsupported; expected "
                       "binary_little_endian [" +
                       path + "]");
    if (w0 == "element" && w1 == "vertex") n = std::stoull(w2);
    if (w0 == "comment" && w1 == "feature_dim") d = std::stoi(w2);
    if (w0 == "property") {
      if (w1 != "float")
        throw InputError("train: PLY property '" + w2 + "' is " + w1 + "; expected float [" + path +
                         "]");
      properties.push_back(w2);
    }
  }
  if (properties != std::vector<std::string>(std::begin(kPlyProperties), std::end(kPlyProperties)))
    throw InputError("train: PLY properties are not the 3DGS layout x..rot_3 [" + path + "]");
  if (d != 1 && d != 3) throw InputError("train: PLY feature_dim must be 1 or 3 [" + path + "]");
  const std::size_t body = end + std::strlen("end_header\n");
  if (data.size() - body < n * kPlyFloats * sizeof(float))
    throw InputError("train: PLY is truncated (" + std::to_string(n) + " vertices) [" + path + "]");
  splat::GaussianModel model;
  model.Resize(n, d);
  const double log_s = std::log(scale_m);
  std::vector<float> row(kPlyFloats);
  for (std::size_t i = 0; i < n; ++i) {
    std::memcpy(row.data(),
                data.data() + body + i * kPlyFloats * sizeof(float),
                kPlyFloats * sizeof(float));
    for (int a = 0; a < 3; ++a) model.means[3 * i + a] = static_cast<float>(row[a] / scale_m);
    for (int c = 0; c < d; ++c) model.features[i * d + c] = row[6 + c];
    model.opacity_logits[i] = row[9];
    for (int a = 0; a < 3; ++a)
      model.log_scales[3 * i + a] = static_cast<float>(row[10 + a] - log_s);
    for (int a = 0; a < 4; ++a) model.quats[4 * i + a] = row[13 + a];
  }
  return model;
}

void WriteTrainedRun(const TrainingScene& scene,
                     const TrainOptions& options,
                     const TrainState& state,
                     const TrainReport& report,
                     const std::string& scene_manifest_path,
                     const std::string& run_dir) {
  const fs::path dir(run_dir);
  WriteGaussianPly(
      state.model, scene.scale_m, scene.center_utm, scene.epsg, (dir / "model.ply").string());
  Json cameras{{"schema_version", kRunSchemaVersion},
               {"feature_dim", options.FeatureDim()},
               {"views", Json::array()}};
  for (std::size_t v = 0; v < scene.views.size(); ++v) {
    Json j = AppearanceJson(state.appearances[v]);
    j["name"] = scene.views[v].name;
    const ViewFlowShift& f = state.flow_shifts[v];
    if (f.iteration > 0) {  // training pixels -> the manifest camera's pixels
      const double k = options.image_downsample;
      j["flow_shift_px"] = {k * f.dx_px, k * f.dy_px};
      j["flow_shift_accepted"] = f.accepted;
      j["flow_shift_iteration"] = f.iteration;
    }
    if (options.learn_wv) j["camera_offset_uv"] = state.camera_offsets[v];
    cameras["views"].push_back(j);
  }
  cameras["test_average"] = AppearanceJson(AverageAppearance(state.appearances));
  util::WriteFileAtomically((dir / "cameras.json").string(), cameras.dump(2) + "\n");

  Json views = Json::array();
  for (const TrainingView& v : scene.views) views.push_back(v.name);
  Json phase = Json::object(), per_iteration = Json::object();
  const int ran = std::max(1, report.iterations - report.start_iteration);
  for (const auto& [name, ms] : report.phase_ms.AsMap()) {
    phase[name] = ms;
    per_iteration[name] = ms / ran;
  }
  const LossTerms& f = report.final_losses;
  Json out = Json::object();
  out["schema_version"] = kRunSchemaVersion;
  out["eogs_version"] = kVersion;
  out["scene_manifest"] =
      scene_manifest_path.empty() ? std::string() : fs::absolute(scene_manifest_path).string();
  out["options"] = Json::parse(TrainOptionsJson(options));
  Json& s = out["scene"];
  s["scale_m"] = scene.scale_m;
  s["min_altitude_m"] = scene.min_altitude_m;
  s["center_utm"] = Vec3Json(scene.center_utm);
  s["epsg"] = scene.epsg;
  s["min_world"] = Vec3Json(scene.min_world);
  s["max_world"] = Vec3Json(scene.max_world);
  s["training_views"] = views;
  Json& sc = out["scaling"];
  sc["bit_depth"] = scene.scaling.bit_depth;
  sc["rule"] = scene.scaling.rule;
  sc["dn_low"] = scene.scaling.dn_low;
  sc["dn_high"] = scene.scaling.dn_high;
  sc["pan_formula"] = scene.scaling.pan_formula;
  sc["clamp"] = "[0, 1]";
  out["iterations"] = report.iterations;
  out["start_iteration"] = report.start_iteration;
  out["wall_time_s"] = report.wall_time_s;
  out["phase_ms_total"] = phase;
  out["phase_ms_per_iteration"] = per_iteration;
  out["peak_rss_bytes"] = report.peak_rss_bytes;
  out["num_gaussians_initial"] = report.num_initial;
  out["num_gaussians_final"] = report.num_final;
  out["densified"] = {{"cloned", report.num_cloned}, {"split", report.num_split}};
  out["photometric_first_10pct"] = report.photometric_first;
  out["photometric_last_10pct"] = report.photometric_last;
  Json& stop = out["stop"];
  stop["early_stopped"] = report.early_stopped;
  stop["iteration"] = report.iterations;
  stop["reason"] = report.stop_reason;
  if (options.early_stop_patience > 0) {
    stop["best_check_iteration"] = report.best_check_iteration;
    stop["best_check_photometric"] = report.best_check_photometric;
  }
  Json& fl = out["final_losses"];
  fl["total"] = f.total;
  fl["photometric"] = f.photometric;
  fl["l1"] = f.l1;
  fl["ssim"] = f.ssim;
  fl["opacity"] = f.opacity;
  fl["shadow_entropy"] = f.shadow_entropy;
  fl["altitude_consistency_m"] = f.altitude_consistency_m;
  fl["colour_consistency"] = f.colour_consistency;
  out["files"]["model"] = "model.ply";
  out["files"]["cameras"] = "cameras.json";
  out["files"]["log"] = "train_log.jsonl";
  util::WriteFileAtomically((dir / "train_report.json").string(), out.dump(2) + "\n");
}

const ViewAppearance& TrainedRun::AppearanceFor(const std::string& view_name) const {
  for (std::size_t v = 0; v < view_names.size(); ++v)
    if (view_names[v] == view_name) return appearances[v];
  return test_appearance;
}

TrainedRun LoadTrainedRun(const std::string& run_dir) {
  const fs::path dir(run_dir);
  TrainedRun run;
  run.run_dir = run_dir;
  const std::string report_path = (dir / "train_report.json").string();
  const Json report = ReadJson(report_path);
  try {
    run.scene_manifest_path = Field(report, "scene_manifest", report_path).get<std::string>();
    const Json& scene = Field(report, "scene", report_path);
    run.scale_m = Field(scene, "scale_m", report_path).get<double>();
    run.min_altitude_m = Field(scene, "min_altitude_m", report_path).get<double>();
    for (const auto& [key, value] : Field(report, "options", report_path).items())
      ApplyTrainOverride(
          "train." + key + "=" + (value.is_string() ? value.get<std::string>() : value.dump()),
          &run.options);
  } catch (const Json::exception& e) {
    throw InputError("train: malformed run report (" + std::string(e.what()) + ") [" + report_path +
                     "]");
  } catch (const ConfigError& e) {
    throw InputError(std::string(e.what()) + " [" + report_path + "]");
  }
  if (!run.scene_manifest_path.empty() && fs::exists(run.scene_manifest_path))
    run.manifest = io::ReadSceneManifest(run.scene_manifest_path);
  run.model = ReadGaussianPly((dir / "model.ply").string(), run.scale_m);
  const std::string cameras_path = (dir / "cameras.json").string();
  const Json cameras = ReadJson(cameras_path);
  const int d = Field(cameras, "feature_dim", cameras_path).get<int>();
  for (const Json& v : Field(cameras, "views", cameras_path)) {
    run.view_names.push_back(Field(v, "name", cameras_path).get<std::string>());
    run.appearances.push_back(AppearanceFromJson(v, d, cameras_path));
    ViewFlowShift shift;
    std::array<double, 2> offset = {0.0, 0.0};
    try {
      if (v.contains("flow_shift_px")) {
        const auto px = v["flow_shift_px"].get<std::array<double, 2>>();
        shift = ViewFlowShift{px[0],
                              px[1],
                              Field(v, "flow_shift_accepted", cameras_path).get<bool>(),
                              Field(v, "flow_shift_iteration", cameras_path).get<int>()};
      }
      if (v.contains("camera_offset_uv"))
        offset = v["camera_offset_uv"].get<std::array<double, 2>>();
    } catch (const Json::exception& e) {
      throw InputError("train: malformed flow shift or camera offset (" + std::string(e.what()) +
                       ") [" + cameras_path + "]");
    }
    run.flow_shifts.push_back(shift);
    run.camera_offsets_uv.push_back(offset);
  }
  run.test_appearance =
      AppearanceFromJson(Field(cameras, "test_average", cameras_path), d, cameras_path);
  return run;
}

AppearanceRender RenderWithAppearance(const TrainedRun& run,
                                      const camera::AffineCamera& camera,
                                      const std::optional<Eigen::Vector3d>& sun_direction_world,
                                      const ViewAppearance& appearance) {
  const int d = run.model.feature_dim;
  splat::RenderSettings settings;
  settings.background = d == 1 ? std::vector<float>{1.0f} : std::vector<float>{1.0f, 0.0f, 1.0f};
  settings.background_altitude_m = static_cast<float>(run.min_altitude_m);
  splat::RenderState state;
  splat::RenderOutput main = splat::RasterizeForward(run.model, camera, settings, &state);
  AppearanceRender out;
  out.shadow = util::ImageF(1, camera.height, camera.width, 1.0f);
  const util::ImageF* shadow = nullptr;
  if (sun_direction_world) {
    camera::AffineCamera sun_camera;
    ShadowMapping mapping;
    MakeSunRender(camera, *sun_direction_world, run.options, &sun_camera, &mapping);
    const splat::RenderOutput sun =
        splat::RasterizeForward(run.model, sun_camera, settings, &state);
    ShadowFactor(main.altitude_m, sun.altitude_m, mapping, &out.shadow);
    shadow = &out.shadow;
  }
  ApplyAppearance(appearance, main.features, shadow, &out.shaded);
  out.raw = std::move(main.features);
  out.altitude_m = std::move(main.altitude_m);
  out.opacity = std::move(main.opacity);
  return out;
}

}  // namespace eogs::train
