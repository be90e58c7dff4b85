// Binary checkpoint of a training run (`--checkpoint-every`, `--resume`): the Gaussian model,
// the Adam states of every parameter group, the per-view appearances and their Adam states, the
// random-number state, the epoch's remaining views, the iteration and the EOGS++ state (early
// stopping counters, last flow shifts, learn-wv offsets and their Adam states). Resuming from it
// gives the same bytes as an uninterrupted run with the same seed and thread count. Layout:
// "EOGSCKPT", u32 version, u64 length + JSON header (options, iteration, view names, counts, RNG
// state), then length-prefixed little-endian arrays in a fixed order.
#pragma once

#include "train/train_options.h"
#include "train/trainer.h"
#include "train/training_scene.h"

#include <string>

namespace eogs::train {

// Writes atomically. Throws IoError.
void SaveCheckpoint(const TrainState& state,
                    const TrainOptions& options,
                    const TrainingScene& scene,
                    const std::string& path);

// The options a checkpoint was written with (its header only). Throws InputError naming the
// file for a missing, truncated or foreign file.
TrainOptions ReadCheckpointOptions(const std::string& path);

// Reads a checkpoint written for `scene` (the same training views by name, in order) into
// *state and returns the options it was written with. Throws InputError naming the file for a
// missing, truncated or foreign file, or one written for other views.
TrainOptions LoadCheckpoint(const std::string& path, const TrainingScene& scene, TrainState* state);

}  // namespace eogs::train
