#include "train/checkpoint.h"

#include "util/atomic_file.h"
#include "util/error.h"

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

namespace eogs::train {
namespace {

using Json = nlohmann::json;
constexpr char kMagic[8] = {'E', 'O', 'G', 'S', 'C', 'K', 'P', 'T'};
constexpr std::uint32_t kVersion = 1;

template <typename T>
void Put(std::string* out, const T& value) {
  out->append(reinterpret_cast<const char*>(&value), sizeof(T));
}

template <typename T>
void PutVector(std::string* out, const std::vector<T>& v) {
  Put<std::uint64_t>(out, v.size());
  out->append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

class Reader {
 public:
  Reader(std::string data, std::string path) : data_(std::move(data)), path_(std::move(path)) {}
  template <typename T>
  T Get() {
    Need(sizeof(T));
    T value;
    std::memcpy(&value, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  template <typename T>
  std::vector<T> GetVector() {
    const auto n = Get<std::uint64_t>();
    if (n > (data_.size() - pos_) / sizeof(T)) Truncated();
    std::vector<T> v(n);
    std::memcpy(v.data(), data_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  std::string GetString(std::size_t n) {
    Need(n);
    std::string s = data_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  [[noreturn]] void Truncated() const {
    throw InputError("train: checkpoint is truncated or corrupt [" + path_ + "]");
  }

 private:
  void Need(std::size_t n) const {
    if (data_.size() - pos_ < n) Truncated();
  }
  std::string data_;
  std::string path_;
  std::size_t pos_ = 0;
};

// The EOGS++ state (early stopping, flow shifts, learn-wv offsets and their Adam states) as
// JSON; doubles round-trip exactly through nlohmann's shortest representation.
Json ExtraStateJson(const TrainState& state) {
  const EarlyStoppingState& e = state.early_stopping;
  Json early{{"sum", e.sum},
             {"count", e.count},
             {"best", std::isfinite(e.best) ? Json(e.best) : Json(nullptr)},  // null = +inf
             {"best_iteration", e.best_iteration},
             {"checks_without_best", e.checks_without_best}};
  Json shifts = Json::array(), offsets = Json::array(), adams = Json::array();
  for (const ViewFlowShift& f : state.flow_shifts)
    shifts.push_back({{"dx_px", f.dx_px},
                      {"dy_px", f.dy_px},
                      {"accepted", f.accepted},
                      {"iteration", f.iteration},
                      {"estimate_px", {f.estimate_dx_px, f.estimate_dy_px}}});
  for (const auto& o : state.camera_offsets) offsets.push_back(o);
  for (const AdamState<double>& a : state.camera_offset_adam)
    adams.push_back({{"m", a.first_moment()}, {"v", a.second_moment()}, {"step", a.step()}});
  return Json{{"early_stopping", early},
              {"flow_shifts", shifts},
              {"camera_offsets", offsets},
              {"camera_offset_adam", adams}};
}

// Reads ExtraStateJson into *s (num_views entries each); throws InputError naming the file.
void ReadExtraState(const Json& j, std::size_t num_views, const std::string& path, TrainState* s) {
  try {
    const Json& e = j.at("early_stopping");
    s->early_stopping.sum = e.at("sum").get<double>();
    s->early_stopping.count = e.at("count").get<std::int64_t>();
    s->early_stopping.best = e.at("best").is_null() ? std::numeric_limits<double>::infinity()
                                                    : e.at("best").get<double>();
    s->early_stopping.best_iteration = e.at("best_iteration").get<int>();
    s->early_stopping.checks_without_best = e.at("checks_without_best").get<int>();
    for (const Json& f : j.at("flow_shifts")) {
      ViewFlowShift shift{f.at("dx_px").get<double>(),
                          f.at("dy_px").get<double>(),
                          f.at("accepted").get<bool>(),
                          f.at("iteration").get<int>()};
      // Checkpoints before flow_frame applied the estimate itself.
      const auto estimate = f.value("estimate_px", std::array<double, 2>{shift.dx_px, shift.dy_px});
      shift.estimate_dx_px = estimate[0];
      shift.estimate_dy_px = estimate[1];
      s->flow_shifts.push_back(shift);
    }
    for (const Json& o : j.at("camera_offsets"))
      s->camera_offsets.push_back(o.get<std::array<double, 2>>());
    for (const Json& a : j.at("camera_offset_adam")) {
      AdamState<double> adam;
      adam.Restore(a.at("m").get<std::vector<double>>(),
                   a.at("v").get<std::vector<double>>(),
                   a.at("step").get<std::int64_t>());
      s->camera_offset_adam.push_back(std::move(adam));
    }
  } catch (const Json::exception& e) {
    throw InputError("train: malformed checkpoint state (" + std::string(e.what()) + ") [" + path +
                     "]");
  }
  if (s->flow_shifts.size() != num_views || s->camera_offsets.size() != num_views ||
      s->camera_offset_adam.size() != num_views)
    throw InputError("train: checkpoint state is not one entry per view [" + path + "]");
}

}  // namespace

void SaveCheckpoint(const TrainState& state,
                    const TrainOptions& options,
                    const TrainingScene& scene,
                    const std::string& path) {
  std::vector<std::string> names;
  for (const TrainingView& v : scene.views) names.push_back(v.name);
  Json header{{"options", Json::parse(TrainOptionsJson(options))},
              {"iteration", state.iteration},
              {"num_gaussians", state.model.size()},
              {"feature_dim", state.model.feature_dim},
              {"num_initial", state.num_initial},
              {"spatial_lr_scale", state.spatial_lr_scale},
              {"rng", state.rng.SaveState()},
              {"view_stack", state.view_stack},
              {"view_names", names},
              {"eogspp_state", ExtraStateJson(state)}};
  // Densification's screen-gradient statistics, only while they are collected.
  const bool has_screen_gradients = !state.screen_gradients.count.empty();
  if (has_screen_gradients) header["screen_gradients"] = true;
  const std::string header_text = header.dump();
  std::string out(kMagic, sizeof(kMagic));
  Put(&out, kVersion);
  Put<std::uint64_t>(&out, header_text.size());
  out += header_text;
  const splat::GaussianModel& m = state.model;
  for (const auto* v : {&m.means, &m.features, &m.opacity_logits, &m.log_scales, &m.quats})
    PutVector(&out, *v);
  for (const auto& adam : state.gaussian_adam) {
    PutVector(&out, adam.first_moment());
    PutVector(&out, adam.second_moment());
    Put<std::int64_t>(&out, adam.step());
  }
  for (std::size_t v = 0; v < state.appearances.size(); ++v) {
    const ViewAppearance& a = state.appearances[v];
    PutVector(&out, a.colour_matrix);
    PutVector(&out, a.colour_bias);
    PutVector(&out, a.in_shadow);
    for (const auto* adam : {&state.colour_adam[v], &state.in_shadow_adam[v]}) {
      PutVector(&out, adam->first_moment());
      PutVector(&out, adam->second_moment());
      Put<std::int64_t>(&out, adam->step());
    }
  }
  if (has_screen_gradients) {
    PutVector(&out, state.screen_gradients.norm_sum);
    PutVector(&out, state.screen_gradients.count);
  }
  util::WriteFileAtomically(path, out);
}

namespace {

Reader OpenCheckpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("train: cannot open checkpoint '" + path + "' (--resume)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return Reader(buffer.str(), path);
}

// Checks the magic and the version and returns the JSON header; `r` is left at the arrays.
Json ReadHeader(Reader* r, const std::string& path) {
  if (r->GetString(sizeof(kMagic)) != std::string(kMagic, sizeof(kMagic)))
    throw InputError("train: not an eogs checkpoint [" + path + "]");
  const auto version = r->Get<std::uint32_t>();
  if (version != kVersion)
    throw InputError("train: checkpoint version " + std::to_string(version) +
                     " unsupported; "
                     "expected " +
                     std::to_string(kVersion) + " [" + path + "]");
  const auto header_size = r->Get<std::uint64_t>();
  Json header = Json::parse(r->GetString(header_size), nullptr, false);
  if (header.is_discarded() || !header.is_object() || !header.contains("options") ||
      !header["options"].is_object())
    r->Truncated();
  return header;
}

// The stored options, through the strict reader (a temporary document keeps one code path).
TrainOptions OptionsOf(const Json& header) {
  TrainOptions options;
  for (const auto& [key, value] : header["options"].items())
    ApplyTrainOverride(
        "train." + key + "=" + (value.is_string() ? value.get<std::string>() : value.dump()),
        &options);
  return options;
}

}  // namespace

TrainOptions ReadCheckpointOptions(const std::string& path) {
  Reader r = OpenCheckpoint(path);
  return OptionsOf(ReadHeader(&r, path));
}

TrainOptions LoadCheckpoint(const std::string& path,
                            const TrainingScene& scene,
                            TrainState* state) {
  Reader r = OpenCheckpoint(path);
  Json header = ReadHeader(&r, path);
  const TrainOptions options = OptionsOf(header);
  std::vector<std::string> names;
  for (const TrainingView& v : scene.views) names.push_back(v.name);
  if (header["view_names"].get<std::vector<std::string>>() != names)
    throw InputError("train: the checkpoint was written for other training views (" +
                     header["view_names"].dump() + "); resume with the same scene [" + path + "]");
  TrainState s;
  s.iteration = header["iteration"].get<int>();
  s.num_initial = header["num_initial"].get<std::uint64_t>();
  s.spatial_lr_scale = header["spatial_lr_scale"].get<double>();
  s.rng.LoadState(header["rng"].get<std::string>());
  s.view_stack = header["view_stack"].get<std::vector<int>>();
  if (header.contains("eogspp_state")) {
    ReadExtraState(header["eogspp_state"], scene.views.size(), path, &s);
  } else {  // written before the EOGS++ state existed: nothing of it has started
    s.flow_shifts.resize(scene.views.size());
    s.camera_offsets.assign(scene.views.size(), {0.0, 0.0});
    s.camera_offset_adam.assign(scene.views.size(), AdamState<double>(2));
  }
  splat::GaussianModel& m = s.model;
  m.feature_dim = header["feature_dim"].get<int>();
  for (auto* v : {&m.means, &m.features, &m.opacity_logits, &m.log_scales, &m.quats})
    *v = r.GetVector<float>();
  for (auto& adam : s.gaussian_adam) {
    auto first = r.GetVector<float>();
    auto second = r.GetVector<float>();
    adam.Restore(std::move(first), std::move(second), r.Get<std::int64_t>());
  }
  for (std::size_t v = 0; v < scene.views.size(); ++v) {
    ViewAppearance a;
    a.dim = m.feature_dim;
    a.colour_matrix = r.GetVector<double>();
    a.colour_bias = r.GetVector<double>();
    a.in_shadow = r.GetVector<double>();
    s.appearances.push_back(std::move(a));
    for (auto* adams : {&s.colour_adam, &s.in_shadow_adam}) {
      auto first = r.GetVector<double>();
      auto second = r.GetVector<double>();
      AdamState<double> adam;
      adam.Restore(std::move(first), std::move(second), r.Get<std::int64_t>());
      adams->push_back(std::move(adam));
    }
  }
  if (header.value("screen_gradients", false)) {
    s.screen_gradients.norm_sum = r.GetVector<double>();
    s.screen_gradients.count = r.GetVector<std::int32_t>();
    if (s.screen_gradients.norm_sum.size() != m.size() ||
        s.screen_gradients.count.size() != m.size())
      r.Truncated();
  }
  try {
    m.CheckShapes();
  } catch (const InternalError&) {
    r.Truncated();
  }
  *state = std::move(s);
  return options;
}

}  // namespace eogs::train
