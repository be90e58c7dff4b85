// Training targets of METHOD §1.8: raw DN images scaled to [0, 1] and arranged for the image
// mode. Scaling: 8-bit data / 255; 11- and 16-bit data by one percentile stretch shared by all
// views and bands, (DN − DN_lo)/(DN_hi − DN_lo) with DN_lo, DN_hi the stretch_low/high
// percentiles of every sample of every given view; then multiplied by train.target_gain (1 = the
// reference). Targets are then clamped to [0, 1] (the reference's clamper).
// Modes: rgb (3 bands -> 3 channels), 3pan (PAN repeated into 3 channels), pan1 (1 channel).
// A 3-band input in a PAN mode uses a PAN-equivalent computed on the scaled bands, then clamped:
//   wv3_mix: PAN = 0.438469·R + 1.1331377·G − 0.6794343·B + 0.0016913427 (the WorldView-3 mix
//            of METHOD §1.8, IGARSS 2024, DOI 10.1109/IGARSS53475.2024.10641439)
//   mean:    PAN = (R + G + B)/3;
// or, with pan_from_rgb = bands (3pan only), the 3 scaled bands as they are (as in rgb).
#pragma once

#include "train/train_options.h"
#include "util/image.h"

#include <string>
#include <vector>

namespace eogs::train {

// How DN became target values (recorded in the run report).
struct TargetScaling {
  int bit_depth = 8;
  std::string rule;         // "divide_by_255" or "percentile_stretch"
  double dn_low = 0;        // DN mapped to 0
  double dn_high = 255;     // DN mapped to 1
  std::string pan_formula;  // "", "wv3_mix", "mean" or "bands" (3-band input in a PAN mode)
};

// Converts the views' raw DN images (each [bands, H, W], same band count) into targets
// ([3, H, W] for rgb and 3pan, [1, H, W] for pan1). Throws InputError naming the view when the
// band count does not suit the mode (rgb needs 3 bands; PAN modes 1 or 3; pan1 with
// pan_from_rgb = bands only 1).
std::vector<util::ImageF> MakeTrainingTargets(const std::vector<util::ImageF>& dn_images,
                                              const std::vector<std::string>& view_names,
                                              int bit_depth,
                                              const TrainOptions& options,
                                              TargetScaling* scaling);

}  // namespace eogs::train
