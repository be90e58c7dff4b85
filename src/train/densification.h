// 3DGS-style densification (METHOD §5.3, the reference's disabled clone/split path; our option,
// off by default): every `every` iterations in (from, until], each Gaussian whose mean
// screen-space gradient |dL/d(u, v)| of the main render (normalised image units, averaged over
// the iterations that gave it one since the previous densification) reaches `grad_threshold`
// is cloned when its largest scale is at most percent_dense × extent, and otherwise split in
// two: children sampled from N(μ, Σ) with scales / 1.6 and the parent's other parameters, the
// parent removed. New rows get zeroed Adam moments (torch's concatenation of zero state).
#pragma once

#include "splat/rasterizer.h"
#include "train/trainer.h"

#include <cstddef>

namespace eogs::train {

struct DensifyParams {
  double grad_threshold = 2e-6;  // mean |dL/d(u, v)|, normalised image units, > 0
  double max_clone_scale = 0;    // world units: clone at or below, split above
};

struct DensifyCounts {
  std::size_t cloned = 0;
  std::size_t split = 0;  // parents split (each replaced by two children)
};

// Zeroed statistics sized like `model`.
splat::ScreenGradientStats ZeroScreenGradientStats(std::size_t num_gaussians);

// Clones and splits state->model as the header says, then zeroes *stats (resized to the new
// model). Split children draw their offsets from state->rng. Requires stats sized like the model.
DensifyCounts Densify(const DensifyParams& params,
                      splat::ScreenGradientStats* stats,
                      TrainState* state);

// Keeps the statistics of the rows where keep[r] != 0 (pruning), in order.
void CompactScreenGradientStats(const std::vector<std::uint8_t>& keep,
                                splat::ScreenGradientStats* stats);

}  // namespace eogs::train
