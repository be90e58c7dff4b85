#include "train/train_options.h"

#include "flow/image_shift.h"
#include "util/error.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <variant>

namespace eogs::train {
namespace {

using Json = nlohmann::json;
using FieldPtr = std::variant<bool TrainOptions::*,
                              int TrainOptions::*,
                              std::uint64_t TrainOptions::*,
                              double TrainOptions::*,
                              std::string TrainOptions::*>;

struct Field {
  const char* name;
  FieldPtr ptr;
};

// Every field of TrainOptions, in declaration order.
const std::vector<Field>& Fields() {
  static const std::vector<Field> fields = {
      {"iterations", &TrainOptions::iterations},
      {"seed", &TrainOptions::seed},
      {"threads", &TrainOptions::threads},
      {"checkpoint_every", &TrainOptions::checkpoint_every},
      {"mode", &TrainOptions::mode},
      {"pan_from_rgb", &TrainOptions::pan_from_rgb},
      {"stretch_low_percentile", &TrainOptions::stretch_low_percentile},
      {"stretch_high_percentile", &TrainOptions::stretch_high_percentile},
      {"target_gain", &TrainOptions::target_gain},
      {"image_downsample", &TrainOptions::image_downsample},
      {"target_density_per_m3", &TrainOptions::target_density_per_m3},
      {"init_box_margin", &TrainOptions::init_box_margin},
      {"init_colour", &TrainOptions::init_colour},
      {"init_opacity", &TrainOptions::init_opacity},
      {"init_knn", &TrainOptions::init_knn},
      {"lr_position", &TrainOptions::lr_position},
      {"lr_features", &TrainOptions::lr_features},
      {"lr_opacity", &TrainOptions::lr_opacity},
      {"lr_scaling", &TrainOptions::lr_scaling},
      {"lr_rotation", &TrainOptions::lr_rotation},
      {"adam_beta1", &TrainOptions::adam_beta1},
      {"adam_beta2", &TrainOptions::adam_beta2},
      {"adam_eps", &TrainOptions::adam_eps},
      {"prune_opacity_logit", &TrainOptions::prune_opacity_logit},
      {"prune_translucent_below", &TrainOptions::prune_translucent_below},
      {"prune_translucent_after", &TrainOptions::prune_translucent_after},
      {"prune_translucent_after_reset", &TrainOptions::prune_translucent_after_reset},
      {"densify_until_iteration", &TrainOptions::densify_until_iteration},
      {"densify_from_iteration", &TrainOptions::densify_from_iteration},
      {"densify_every", &TrainOptions::densify_every},
      {"densify_grad_threshold", &TrainOptions::densify_grad_threshold},
      {"densify_percent_dense", &TrainOptions::densify_percent_dense},
      {"lr_camera", &TrainOptions::lr_camera},
      {"camera_adam_eps", &TrainOptions::camera_adam_eps},
      {"in_shadow_init", &TrainOptions::in_shadow_init},
      {"lambda_dssim", &TrainOptions::lambda_dssim},
      {"ssim_window", &TrainOptions::ssim_window},
      {"ssim_sigma", &TrainOptions::ssim_sigma},
      {"weight_photometric", &TrainOptions::weight_photometric},
      {"weight_opacity", &TrainOptions::weight_opacity},
      {"weight_shadow_entropy", &TrainOptions::weight_shadow_entropy},
      {"weight_altitude_consistency", &TrainOptions::weight_altitude_consistency},
      {"weight_colour_consistency", &TrainOptions::weight_colour_consistency},
      {"shadow_start_iteration", &TrainOptions::shadow_start_iteration},
      {"shadow_slope_per_m", &TrainOptions::shadow_slope_per_m},
      {"sun_enlargement", &TrainOptions::sun_enlargement},
      {"sun_render_scale", &TrainOptions::sun_render_scale},
      {"out_of_frame_altitude_m", &TrainOptions::out_of_frame_altitude_m},
      {"consistency_start_iteration", &TrainOptions::consistency_start_iteration},
      {"perturbation_extent", &TrainOptions::perturbation_extent},
      {"consistency_tolerance_m", &TrainOptions::consistency_tolerance_m},
      {"consistency_render_scale", &TrainOptions::consistency_render_scale},
      {"opacity_reset_interval", &TrainOptions::opacity_reset_interval},
      {"opacity_reset_value", &TrainOptions::opacity_reset_value},
      {"opacity_reset_after_shadows", &TrainOptions::opacity_reset_after_shadows},
      {"early_stop_patience", &TrainOptions::early_stop_patience},
      {"early_stop_check_every", &TrainOptions::early_stop_check_every},
      {"early_stop_at_cycle_end", &TrainOptions::early_stop_at_cycle_end},
      {"flow_estimator", &TrainOptions::flow_estimator},
      {"flow_dis_preset", &TrainOptions::flow_dis_preset},
      {"flow_dis_refinement_iterations", &TrainOptions::flow_dis_refinement_iterations},
      {"flow_reduction", &TrainOptions::flow_reduction},
      {"flow_frame", &TrainOptions::flow_frame},
      {"flow_max_shift_px", &TrainOptions::flow_max_shift_px},
      {"flow_smoothing", &TrainOptions::flow_smoothing},
      {"flow_start_iteration", &TrainOptions::flow_start_iteration},
      {"learn_wv", &TrainOptions::learn_wv},
      {"learn_wv_start_iteration", &TrainOptions::learn_wv_start_iteration},
  };
  return fields;
}

std::string Suffix(const std::string& source) { return source.empty() ? "" : " [" + source + "]"; }

std::string AllowedKeys() {
  std::string keys;
  for (const Field& f : Fields()) keys += (keys.empty() ? "" : ", ") + std::string(f.name);
  return keys;
}

const Field* FindField(const std::string& name) {
  for (const Field& f : Fields())
    if (name == f.name) return &f;
  return nullptr;
}

// Sets one field from a JSON value; throws ConfigError naming the key on a wrong type.
void SetField(const Field& field,
              const Json& value,
              const std::string& source,
              TrainOptions* options) {
  const std::string key = std::string("train.") + field.name;
  std::visit(
      [&](auto ptr) {
        using V = std::remove_reference_t<decltype(options->*ptr)>;
        if constexpr (std::is_same_v<V, std::string>) {
          if (!value.is_string())
            throw ConfigError("config: '" + key + "' must be a string, got " + value.dump() +
                              Suffix(source));
          options->*ptr = value.get<std::string>();
        } else if constexpr (std::is_same_v<V, bool>) {
          if (!value.is_boolean())
            throw ConfigError("config: '" + key + "' must be true or false, got " + value.dump() +
                              Suffix(source));
          options->*ptr = value.get<bool>();
        } else if constexpr (std::is_same_v<V, double>) {
          if (!value.is_number())
            throw ConfigError("config: '" + key + "' must be a number, got " + value.dump() +
                              Suffix(source));
          options->*ptr = value.get<double>();
        } else {
          if (!value.is_number_integer() || (std::is_unsigned_v<V> && value.get<double>() < 0))
            throw ConfigError("config: '" + key + "' must be an integer" +
                              (std::is_unsigned_v<V> ? std::string(" >= 0") : std::string()) +
                              ", got " + value.dump() + Suffix(source));
          options->*ptr = value.get<V>();
        }
      },
      field.ptr);
}

Json FieldValue(const Field& field, const TrainOptions& options) {
  return std::visit([&](auto ptr) { return Json(options.*ptr); }, field.ptr);
}

template <typename V>
void Require(
    bool ok, const char* field, const std::string& expected, V value, const std::string& source) {
  if (ok) return;
  std::ostringstream out;
  out << "config: 'train." << field << "' must be " << expected << ", got " << value
      << Suffix(source);
  throw ConfigError(out.str());
}

}  // namespace

void TrainOptions::Check(const std::string& source) const {
  const auto& s = source;
  Require(iterations >= 1, "iterations", ">= 1", iterations, s);
  Require(threads >= 0, "threads", ">= 0", threads, s);
  Require(checkpoint_every >= 0, "checkpoint_every", ">= 0", checkpoint_every, s);
  Require(mode == "rgb" || mode == "3pan" || mode == "pan1",
          "mode",
          "one of rgb, 3pan, pan1",
          "'" + mode + "'",
          s);
  Require(pan_from_rgb == "wv3_mix" || pan_from_rgb == "mean" || pan_from_rgb == "bands",
          "pan_from_rgb",
          "one of wv3_mix, mean, bands",
          "'" + pan_from_rgb + "'",
          s);
  Require(stretch_low_percentile >= 0 && stretch_low_percentile < 50,
          "stretch_low_percentile",
          "in [0, 50)",
          stretch_low_percentile,
          s);
  Require(stretch_high_percentile > 50 && stretch_high_percentile <= 100,
          "stretch_high_percentile",
          "in (50, 100]",
          stretch_high_percentile,
          s);
  Require(target_gain > 0 && target_gain <= 1, "target_gain", "in (0, 1]", target_gain, s);
  Require(image_downsample >= 1, "image_downsample", ">= 1", image_downsample, s);
  Require(target_density_per_m3 > 0 && std::isfinite(target_density_per_m3),
          "target_density_per_m3",
          "> 0",
          target_density_per_m3,
          s);
  Require(init_box_margin >= 1, "init_box_margin", ">= 1", init_box_margin, s);
  Require(std::isfinite(init_colour), "init_colour", "finite", init_colour, s);
  Require(init_opacity > 0 && init_opacity < 1, "init_opacity", "in (0, 1)", init_opacity, s);
  Require(init_knn >= 1, "init_knn", ">= 1", init_knn, s);
  const std::pair<const char*, double> rates[] = {{"lr_position", lr_position},
                                                  {"lr_features", lr_features},
                                                  {"lr_opacity", lr_opacity},
                                                  {"lr_scaling", lr_scaling},
                                                  {"lr_rotation", lr_rotation},
                                                  {"lr_camera", lr_camera}};
  for (const auto& [name, value] : rates) Require(value >= 0, name, ">= 0", value, s);
  Require(adam_beta1 >= 0 && adam_beta1 < 1, "adam_beta1", "in [0, 1)", adam_beta1, s);
  Require(adam_beta2 >= 0 && adam_beta2 < 1, "adam_beta2", "in [0, 1)", adam_beta2, s);
  Require(adam_eps > 0, "adam_eps", "> 0", adam_eps, s);
  Require(camera_adam_eps > 0, "camera_adam_eps", "> 0", camera_adam_eps, s);
  Require(
      std::isfinite(prune_opacity_logit), "prune_opacity_logit", "finite", prune_opacity_logit, s);
  Require(prune_translucent_below >= 0 && prune_translucent_below < 1,
          "prune_translucent_below",
          "in [0, 1)",
          prune_translucent_below,
          s);
  Require(
      prune_translucent_after >= 0, "prune_translucent_after", ">= 0", prune_translucent_after, s);
  Require(prune_translucent_after_reset >= 0,
          "prune_translucent_after_reset",
          ">= 0",
          prune_translucent_after_reset,
          s);
  Require(
      densify_until_iteration >= 0, "densify_until_iteration", ">= 0", densify_until_iteration, s);
  Require(densify_from_iteration >= 0, "densify_from_iteration", ">= 0", densify_from_iteration, s);
  Require(densify_every >= 1, "densify_every", ">= 1", densify_every, s);
  Require(densify_grad_threshold > 0 && std::isfinite(densify_grad_threshold),
          "densify_grad_threshold",
          "> 0",
          densify_grad_threshold,
          s);
  Require(densify_percent_dense > 0 && std::isfinite(densify_percent_dense),
          "densify_percent_dense",
          "> 0",
          densify_percent_dense,
          s);
  Require(
      in_shadow_init >= 0 && in_shadow_init <= 1, "in_shadow_init", "in [0, 1]", in_shadow_init, s);
  Require(lambda_dssim >= 0 && lambda_dssim <= 1, "lambda_dssim", "in [0, 1]", lambda_dssim, s);
  Require(ssim_window >= 1 && ssim_window % 2 == 1, "ssim_window", "odd and >= 1", ssim_window, s);
  Require(ssim_sigma > 0, "ssim_sigma", "> 0", ssim_sigma, s);
  const std::pair<const char*, double> weights[] = {
      {"weight_photometric", weight_photometric},
      {"weight_opacity", weight_opacity},
      {"weight_shadow_entropy", weight_shadow_entropy},
      {"weight_altitude_consistency", weight_altitude_consistency},
      {"weight_colour_consistency", weight_colour_consistency}};
  for (const auto& [name, value] : weights)
    Require(value >= 0 && std::isfinite(value), name, ">= 0", value, s);
  Require(shadow_slope_per_m > 0, "shadow_slope_per_m", "> 0", shadow_slope_per_m, s);
  Require(sun_enlargement >= 1, "sun_enlargement", ">= 1", sun_enlargement, s);
  Require(sun_render_scale > 0 && sun_render_scale <= 1,
          "sun_render_scale",
          "in (0, 1]",
          sun_render_scale,
          s);
  Require(std::isfinite(out_of_frame_altitude_m),
          "out_of_frame_altitude_m",
          "finite",
          out_of_frame_altitude_m,
          s);
  Require(perturbation_extent >= 0, "perturbation_extent", ">= 0", perturbation_extent, s);
  Require(
      consistency_tolerance_m > 0, "consistency_tolerance_m", "> 0", consistency_tolerance_m, s);
  Require(consistency_render_scale > 0 && consistency_render_scale <= 1,
          "consistency_render_scale",
          "in (0, 1]",
          consistency_render_scale,
          s);
  Require(opacity_reset_interval >= 0, "opacity_reset_interval", ">= 0", opacity_reset_interval, s);
  Require(opacity_reset_after_shadows >= 0,
          "opacity_reset_after_shadows",
          ">= 0",
          opacity_reset_after_shadows,
          s);
  Require(opacity_reset_value > 0 && opacity_reset_value < 1,
          "opacity_reset_value",
          "in (0, 1)",
          opacity_reset_value,
          s);
  Require(early_stop_patience >= 0, "early_stop_patience", ">= 0", early_stop_patience, s);
  Require(early_stop_check_every >= 0, "early_stop_check_every", ">= 0", early_stop_check_every, s);
  Require(flow_estimator == "none" || flow::ShiftEstimatorFromName(flow_estimator).has_value(),
          "flow_estimator",
          "one of none, dis, phase_correlate, ecc",
          "'" + flow_estimator + "'",
          s);
  Require(flow::DisPresetFromName(flow_dis_preset).has_value(),
          "flow_dis_preset",
          "one of ultrafast, fast, medium",
          "'" + flow_dis_preset + "'",
          s);
  Require(flow_dis_refinement_iterations >= -1,
          "flow_dis_refinement_iterations",
          ">= -1 (-1 = the preset's)",
          flow_dis_refinement_iterations,
          s);
  Require(flow::ShiftReductionFromName(flow_reduction).has_value(),
          "flow_reduction",
          "one of median, mean",
          "'" + flow_reduction + "'",
          s);
  Require(flow_frame == "free" || flow_frame == "first_view" || flow_frame == "mean" ||
              flow_frame == "scene",
          "flow_frame",
          "one of free, first_view, mean, scene",
          "'" + flow_frame + "'",
          s);
  Require(flow_max_shift_px > 0, "flow_max_shift_px", "> 0", flow_max_shift_px, s);
  Require(flow_smoothing > 0 && flow_smoothing <= 1,
          "flow_smoothing",
          "in (0, 1]",
          flow_smoothing,
          s);
  Require(flow_start_iteration >= 0, "flow_start_iteration", ">= 0", flow_start_iteration, s);
  Require(learn_wv_start_iteration >= 0,
          "learn_wv_start_iteration",
          ">= 0",
          learn_wv_start_iteration,
          s);
}

std::vector<std::string> PresetNames() { return {"eogs", "eogspp"}; }

TrainOptions PresetOptions(const std::string& name) {
  TrainOptions o;
  if (name == "eogs") return o;
  if (name != "eogspp")
    throw ConfigError("--preset: unknown preset '" + name + "'; expected one of eogs, eogspp");
  o.iterations = 40000;
  o.mode = "3pan";
  // A PAN input is repeated into the 3 channels; a 3-band input trains on its bands as they are
  // (DESIGN §2): on JAX_068's pansharpened RGB the PAN-equivalent loses to them (README).
  o.pan_from_rgb = "bands";
  o.opacity_reset_interval = 3000;
  // The paper's value, not the code's 0.01: on JAX_068 it scored better on 8 views (two seeds)
  // and on 17 (nadir/TSDF 0.98/1.03 m at its early stop, 0.95/0.93 at iteration 11 000, against
  // 1.07/1.11 for 0.01 at its early stop; README).
  o.opacity_reset_value = 0.05;
  o.early_stop_patience = 600;
  o.early_stop_check_every = 10;
  // The reference's stop lands wherever best + 6000 falls in the reset cycle; at the cycle's end
  // the same JAX_068 17-view run scored nadir/TSDF 0.95/0.97 m (iteration 20 999) against
  // 0.98/1.03 at the reference's stop 600 iterations after a reset (18 600; README).
  o.early_stop_at_cycle_end = true;
  o.flow_estimator = "dis";
  o.flow_frame = "scene";
  // The reference's per-visit warp oscillates (train_options.h); damped, the EOGS++ preset
  // scored nadir/TSDF 1.07/1.11 m against 1.15/1.19 (JAX_068, 17 views, README).
  o.flow_smoothing = 0.2;
  // With the resets 0.2, the EOGS default, scored worse (JAX_068, PAN-equivalent targets: nadir
  // 1.86 against 1.73 m; README).
  o.prune_translucent_below = 0.1;
  return o;
}

TrainOptions ReadTrainConfig(const std::string& path, const TrainOptions& base) {
  std::ifstream in(path);
  if (!in) throw ConfigError("config: cannot open '" + path + "'");
  Json doc;
  try {
    doc = Json::parse(in);
  } catch (const Json::exception& e) {
    throw ConfigError("config: malformed JSON; " + std::string(e.what()) + Suffix(path));
  }
  if (!doc.is_object()) throw ConfigError("config: the document must be an object" + Suffix(path));
  for (const auto& [key, value] : doc.items()) {
    if (key != "schema_version" && key != "train")
      throw ConfigError("config: unknown key '" + key + "'; allowed: schema_version, train" +
                        Suffix(path));
  }
  if (doc.contains("schema_version")) {
    const Json& v = doc["schema_version"];
    if (!v.is_string() || v.get<std::string>().rfind("1.", 0) != 0)
      throw ConfigError("config: 'schema_version' must be \"1.x\", got " + v.dump() + Suffix(path));
  }
  TrainOptions options = base;
  if (doc.contains("train")) {
    const Json& train = doc["train"];
    if (!train.is_object())
      throw ConfigError("config: 'train' must be an object, got " + train.dump() + Suffix(path));
    for (const auto& [key, value] : train.items()) {
      const Field* field = FindField(key);
      if (!field)
        throw ConfigError("config: unknown key 'train." + key + "'; allowed: " + AllowedKeys() +
                          Suffix(path));
      SetField(*field, value, path, &options);
    }
  }
  options.Check(path);
  return options;
}

void ApplyTrainOverride(const std::string& assignment, TrainOptions* options) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos)
    throw ConfigError("--set: expected 'train.<field>=<value>', got '" + assignment + "'");
  std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  if (key.rfind("train.", 0) != 0)
    throw ConfigError("--set: unknown section in '" + key + "'; expected 'train.<field>'");
  const Field* field = FindField(key.substr(6));
  if (!field) throw ConfigError("--set: unknown key '" + key + "'; allowed: " + AllowedKeys());
  Json value;
  if (std::holds_alternative<std::string TrainOptions::*>(field->ptr)) {
    value = text;
  } else {
    try {
      value = Json::parse(text);
    } catch (const Json::exception&) {
      throw ConfigError("--set: '" + key + "' must be a number or true/false, got '" + text + "'");
    }
  }
  SetField(*field, value, "--set", options);
}

std::string TrainOptionsJson(const TrainOptions& options) {
  Json out = Json::object();
  for (const Field& f : Fields()) out[f.name] = FieldValue(f, options);
  return out.dump();
}

std::vector<std::string> TrainOptionNames() {
  std::vector<std::string> names;
  for (const Field& f : Fields()) names.push_back(f.name);
  return names;
}

}  // namespace eogs::train
