#include "train/training_targets.h"

#include "util/check.h"
#include "util/error.h"

#include <algorithm>
#include <cmath>

namespace eogs::train {
namespace {

double Percentile(std::vector<float>* values, double percent) {
  if (values->empty()) return 0;
  const std::size_t k = static_cast<std::size_t>(
      std::llround(percent / 100.0 * static_cast<double>(values->size() - 1)));
  std::nth_element(
      values->begin(), values->begin() + static_cast<std::ptrdiff_t>(k), values->end());
  return (*values)[k];
}

}  // namespace

std::vector<util::ImageF> MakeTrainingTargets(const std::vector<util::ImageF>& dn_images,
                                              const std::vector<std::string>& view_names,
                                              int bit_depth,
                                              const TrainOptions& options,
                                              TargetScaling* scaling) {
  EOGS_CHECK_EQ(dn_images.size(), view_names.size());
  const bool pan_mode = options.mode != "rgb";
  for (std::size_t v = 0; v < dn_images.size(); ++v) {
    const int bands = dn_images[v].channels();
    if ((!pan_mode && bands != 3) || (pan_mode && bands != 1 && bands != 3))
      throw InputError("train: view '" + view_names[v] + "' has " + std::to_string(bands) +
                       " bands; mode '" + options.mode + "' needs " + (pan_mode ? "1 or 3" : "3") +
                       " (train.mode=" + options.mode + ")");
    if (options.mode == "pan1" && bands == 3 && options.pan_from_rgb == "bands")
      throw InputError("train: view '" + view_names[v] +
                       "' has 3 bands; mode 'pan1' needs one channel, and "
                       "train.pan_from_rgb=bands keeps the three: use wv3_mix or mean");
  }
  TargetScaling s;
  s.bit_depth = bit_depth;
  if (bit_depth <= 8) {
    s.rule = "divide_by_255";
    s.dn_low = 0;
    s.dn_high = 255;
  } else {
    s.rule = "percentile_stretch";
    std::vector<float> all;
    for (const auto& img : dn_images) all.insert(all.end(), img.data().begin(), img.data().end());
    s.dn_low = Percentile(&all, options.stretch_low_percentile);
    s.dn_high = Percentile(&all, options.stretch_high_percentile);
    if (!(s.dn_high > s.dn_low))
      throw InputError("train: the images have no contrast for the percentile stretch (DN " +
                       std::to_string(s.dn_low) + " to " + std::to_string(s.dn_high) + ")");
  }
  s.dn_high = s.dn_low + (s.dn_high - s.dn_low) / options.target_gain;
  const float offset = static_cast<float>(s.dn_low);
  const float inv = static_cast<float>(1.0 / (s.dn_high - s.dn_low));
  const auto scaled = [&](float dn) { return (dn - offset) * inv; };
  const auto clamp01 = [](float x) { return std::clamp(x, 0.0f, 1.0f); };
  std::vector<util::ImageF> targets;
  for (const auto& img : dn_images) {
    const int h = img.height(), w = img.width();
    const std::size_t plane = img.plane_size();
    const int out_channels = options.mode == "pan1" ? 1 : 3;
    util::ImageF target(out_channels, h, w);
    const bool bands_as_they_are =
        !pan_mode || (img.channels() == 3 && options.pan_from_rgb == "bands");
    if (bands_as_they_are) {
      if (pan_mode) s.pan_formula = "bands";
      for (int c = 0; c < 3; ++c)
        for (std::size_t i = 0; i < plane; ++i)
          target.plane(c)[i] = clamp01(scaled(img.plane(c)[i]));
    } else {
      std::vector<float> pan(plane);
      if (img.channels() == 1) {
        for (std::size_t i = 0; i < plane; ++i) pan[i] = clamp01(scaled(img.plane(0)[i]));
      } else {
        s.pan_formula = options.pan_from_rgb;
        for (std::size_t i = 0; i < plane; ++i) {
          const float r = scaled(img.plane(0)[i]), g = scaled(img.plane(1)[i]),
                      b = scaled(img.plane(2)[i]);
          const float p = options.pan_from_rgb == "mean"
                              ? (r + g + b) / 3.0f
                              : 0.438469f * r + 1.1331377f * g - 0.6794343f * b + 0.0016913427f;
          pan[i] = clamp01(p);
        }
      }
      for (int c = 0; c < out_channels; ++c) std::copy(pan.begin(), pan.end(), target.plane(c));
    }
    targets.push_back(std::move(target));
  }
  *scaling = s;
  return targets;
}

}  // namespace eogs::train
