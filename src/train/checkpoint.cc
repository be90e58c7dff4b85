#include "train/checkpoint.h"

#include "util/atomic_file.h"
#include "util/error.h"

#include <nlohmann/json.hpp>

#include <cstring>
#include <fstream>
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
              {"view_names", names}};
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
  util::WriteFileAtomically(path, out);
}

TrainOptions LoadCheckpoint(const std::string& path,
                            const TrainingScene& scene,
                            TrainState* state) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("train: cannot open checkpoint '" + path + "' (--resume)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  Reader r(buffer.str(), path);
  if (r.GetString(sizeof(kMagic)) != std::string(kMagic, sizeof(kMagic)))
    throw InputError("train: not an eogs checkpoint [" + path + "]");
  const auto version = r.Get<std::uint32_t>();
  if (version != kVersion)
    throw InputError("train: checkpoint version " + std::to_string(version) +
                     " unsupported; "
                     "expected " +
                     std::to_string(kVersion) + " [" + path + "]");
  const auto header_size = r.Get<std::uint64_t>();
  const Json header = Json::parse(r.GetString(header_size), nullptr, false);
  if (header.is_discarded()) r.Truncated();
  // The options, through the strict reader (a temporary document keeps one code path).
  TrainOptions options;
  for (const auto& [key, value] : header["options"].items())
    ApplyTrainOverride(
        "train." + key + "=" + (value.is_string() ? value.get<std::string>() : value.dump()),
        &options);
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
  try {
    m.CheckShapes();
  } catch (const InternalError&) {
    r.Truncated();
  }
  *state = std::move(s);
  return options;
}

}  // namespace eogs::train
