#include "eval/dsm_metrics.h"

#include "util/check.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace eogs::eval {

double Quantile(std::vector<double>& values, double q) {
  EOGS_CHECK(!values.empty() && q >= 0.0 && q <= 1.0);
  const double position = q * static_cast<double>(values.size() - 1);
  const auto lower = static_cast<std::size_t>(std::floor(position));
  const double fraction = position - static_cast<double>(lower);
  std::nth_element(values.begin(), values.begin() + lower, values.end());
  const double low = values[lower];
  if (fraction == 0.0 || lower + 1 >= values.size()) return low;
  const double high = *std::min_element(values.begin() + lower + 1, values.end());
  return low + fraction * (high - low);
}

ErrorStatistics ComputeErrorStatistics(const std::vector<double>& errors) {
  std::vector<double> finite;
  finite.reserve(errors.size());
  for (const double e : errors) {
    if (std::isfinite(e)) finite.push_back(e);
  }
  ErrorStatistics stats;
  stats.count = static_cast<long>(finite.size());
  if (finite.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    stats.mae_m = stats.rmse_m = stats.mean_m = stats.median_m = stats.nmad_m = stats.p95_abs_m =
        stats.max_abs_m = nan;
    return stats;
  }
  double sum = 0.0, sum_abs = 0.0, sum_sq = 0.0, max_abs = 0.0;
  for (const double e : finite) {
    sum += e;
    sum_abs += std::abs(e);
    sum_sq += e * e;
    max_abs = std::max(max_abs, std::abs(e));
  }
  const double n = static_cast<double>(finite.size());
  stats.mae_m = sum_abs / n;
  stats.rmse_m = std::sqrt(sum_sq / n);
  stats.mean_m = sum / n;
  stats.max_abs_m = max_abs;
  std::vector<double> work = finite;
  stats.median_m = Quantile(work, 0.5);
  for (std::size_t i = 0; i < finite.size(); ++i) work[i] = std::abs(finite[i] - stats.median_m);
  stats.nmad_m = 1.4826 * Quantile(work, 0.5);
  for (std::size_t i = 0; i < finite.size(); ++i) work[i] = std::abs(finite[i]);
  stats.p95_abs_m = Quantile(work, 0.95);
  return stats;
}

}  // namespace eogs::eval
