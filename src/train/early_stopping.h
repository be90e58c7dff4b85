// Early stopping on the training photometric loss (METHOD §5.5, operator "min"): the losses
// of the iterations since the previous check are averaged at each check; a strictly lower mean
// becomes the best and resets the counter, anything else increments it; training stops when the
// counter reaches the patience. No minimum improvement; a mean of exactly 0 (or no loss since
// the last check) skips the check.
#pragma once

#include <cstdint>
#include <limits>

namespace eogs::train {

// Everything the rule remembers (a checkpoint stores it).
struct EarlyStoppingState {
  double sum = 0;  // photometric losses added since the previous check
  std::int64_t count = 0;
  double best = std::numeric_limits<double>::infinity();  // best check mean so far
  int best_iteration = 0;                                 // iteration of the check that set `best`
  int checks_without_best = 0;                            // the counter
};

class EarlyStopping {
 public:
  // patience >= 1: checks without a new best before Check returns true.
  explicit EarlyStopping(int patience, EarlyStoppingState state = {});

  // Adds one photometric-loss evaluation.
  void Add(double photometric_loss);

  // A check at `iteration`: reduces the losses added since the previous check and returns true
  // when training must stop now.
  bool Check(int iteration);

  // Whether the last check left `patience` or more checks without a new best.
  bool exhausted() const { return state_.checks_without_best >= patience_; }

  const EarlyStoppingState& state() const { return state_; }

 private:
  int patience_;
  EarlyStoppingState state_;
};

}  // namespace eogs::train
