// Adam (Kingma & Ba 2015) as torch.optim.Adam computes it, for one parameter group:
//   m ← β1·m + (1 − β1)·g,  v ← β2·v + (1 − β2)·g²,
//   p ← p − (lr / (1 − β1^t)) · m / (sqrt(v) / sqrt(1 − β2^t) + eps),
// no weight decay. The state (m, v, t) can be compacted with the parameters when rows are
// pruned, so that it stays aligned with them (METHOD §5.3).
#pragma once

#include <cstdint>
#include <vector>

namespace eogs::train {

struct AdamHyper {
  double lr = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-15;
};

template <typename T>
class AdamState {
 public:
  AdamState() = default;
  explicit AdamState(std::size_t size) : m_(size, T(0)), v_(size, T(0)) {}

  // One step on `params` with gradient `grads` (same size as the state).
  void Step(const AdamHyper& hyper, const std::vector<T>& grads, std::vector<T>* params);

  // Sets both moments to zero, keeping the step count (torch's reset of exp_avg and
  // exp_avg_sq in the 3DGS opacity reset, METHOD §5.4).
  void ZeroMoments();

  // Keeps row r (each row `stride` values) where keep[r] != 0, in order.
  void Compact(const std::vector<std::uint8_t>& keep, int stride);

  std::size_t size() const { return m_.size(); }
  std::int64_t step() const { return step_; }
  const std::vector<T>& first_moment() const { return m_; }
  const std::vector<T>& second_moment() const { return v_; }
  // For checkpoints: replaces the whole state.
  void Restore(std::vector<T> m, std::vector<T> v, std::int64_t step);

 private:
  std::vector<T> m_;
  std::vector<T> v_;
  std::int64_t step_ = 0;
};

// Keeps row r of `values` (each row `stride` values) where keep[r] != 0, in order.
template <typename T>
void CompactRows(const std::vector<std::uint8_t>& keep, int stride, std::vector<T>* values);

}  // namespace eogs::train
