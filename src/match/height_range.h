// Scene height range without ground truth (METHOD, table at the top): robust low/high
// percentiles of the triangulated tie-point heights, widened by a small margin below and, above,
// by a margin that grows with the sampled relief.
#pragma once

#include <vector>

namespace eogs::match {

struct HeightRangeOptions {
  double low_percentile = 1.0;    // of the tie-point heights; [0, high)
  double high_percentile = 99.0;  // (low, 100]
  // Subtracted from the low percentile; >= 0. The ground is densely sampled (JAX_068: p1 −26.6 m
  // for a LiDAR minimum of −26.3; `eogs synth`: −26.6 for −26.2), and every metre of box below
  // the ground costs accuracy: the training's transparent pixels read the box's lowest altitude
  // (METHOD §3.3). On JAX_068 (EOGS preset, rgb, seed 1337, the top at 59.2 m) 8 m scored TSDF /
  // nadir 1.44 / 1.45 m, 1 m 1.28 / 1.31 (the LiDAR range −27.3 .. 30.2: 1.24 / 1.27).
  double bottom_margin_m = 1.0;
  // The margin above the high percentile is max(top_margin_min_m, top_margin_fraction × (high −
  // low percentile)); both >= 0. Tie points sample tall structures sparsely: on JAX_068 the 99th
  // percentile is 22.3 m for a LiDAR maximum of 29.2 m.
  double top_margin_min_m = 8.0;
  // Tall isolated structures get few tie points or none: on `eogs synth`'s 128 m scenes (1 m
  // GSD, seeds 1–4) the 99th percentile lies 5.4–17.4 m under the highest roof (a 40 m tower
  // without a single tie point on seed 3), which a fixed 8 m misses on seeds 1 and 3; 0.75 of the
  // 25–36 m sampled relief covers all four (JAX_068: 22.2 + 36.8 = 59.0 m for a LiDAR maximum of
  // 29.2 m). A roof above the range cannot be initialised (the Gaussians are drawn inside it), so
  // the range errs on the high side, where it costs little (JAX_068, the bottom at −34.6 m: a top
  // at 38 m instead of 59.2 scored 1.40 / 1.39 m against 1.44 / 1.45).
  double top_margin_fraction = 0.75;
  int min_points = 20;  // fewer triangulated tie points: NumericError; >= 1

  // Throws ConfigError naming the field.
  void Check() const;
};

struct HeightRangeEstimate {
  double min_m = 0;  // ellipsoidal metres
  double max_m = 0;
  double low_percentile_m = 0;  // the percentiles before the margin
  double high_percentile_m = 0;
  double top_margin_m = 0;  // the margin applied above (see top_margin_fraction)
  int num_points = 0;
};

// `heights_m`: ellipsoidal heights of the triangulated tie points (non-finite values ignored).
// Percentiles by linear interpolation between order statistics. Throws ConfigError for bad options
// and InputError when fewer than min_points heights are usable ("too few tie points").
HeightRangeEstimate EstimateHeightRange(const std::vector<double>& heights_m,
                                        const HeightRangeOptions& options = {});

}  // namespace eogs::match
