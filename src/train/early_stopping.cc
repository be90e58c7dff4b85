#include "train/early_stopping.h"

#include "util/check.h"

namespace eogs::train {

EarlyStopping::EarlyStopping(int patience, EarlyStoppingState state)
    : patience_(patience), state_(state) {
  EOGS_CHECK(patience >= 1);
}

void EarlyStopping::Add(double photometric_loss) {
  state_.sum += photometric_loss;
  ++state_.count;
}

bool EarlyStopping::Check(int iteration) {
  const double mean = state_.count > 0 ? state_.sum / static_cast<double>(state_.count) : 0.0;
  state_.sum = 0;
  state_.count = 0;
  if (mean == 0.0) return false;
  if (mean < state_.best) {
    state_.best = mean;
    state_.best_iteration = iteration;
    state_.checks_without_best = 0;
    return false;
  }
  ++state_.checks_without_best;
  return state_.checks_without_best >= patience_;
}

}  // namespace eogs::train
