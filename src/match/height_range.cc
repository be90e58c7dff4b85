#include "match/height_range.h"

#include "util/error.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace eogs::match {
namespace {

// Linear interpolation between the order statistics of sorted `values` (numpy's default).
double Percentile(const std::vector<double>& sorted, double percent) {
  const double position = percent / 100.0 * static_cast<double>(sorted.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  const double weight = position - static_cast<double>(below);
  return sorted[below] * (1.0 - weight) + sorted[above] * weight;
}

}  // namespace

void HeightRangeOptions::Check() const {
  if (!(low_percentile >= 0 && low_percentile < high_percentile && high_percentile <= 100)) {
    std::ostringstream message;
    message << "match: height-range percentiles must satisfy 0 <= low < high <= 100 "
            << "(height_range.low_percentile=" << low_percentile
            << ", height_range.high_percentile=" << high_percentile << ")";
    throw ConfigError(message.str());
  }
  for (const auto& [name, value] :
       {std::pair<const char*, double>{"bottom_margin_m", bottom_margin_m},
        {"top_margin_min_m", top_margin_min_m}}) {
    if (!(value >= 0) || !std::isfinite(value)) {
      std::ostringstream message;
      message << "match: 'height_range." << name << "' must be a finite number >= 0, got " << value;
      throw ConfigError(message.str());
    }
  }
  if (!(top_margin_fraction >= 0) || !std::isfinite(top_margin_fraction)) {
    std::ostringstream message;
    message << "match: 'height_range.top_margin_fraction' must be a finite number >= 0, got "
            << top_margin_fraction;
    throw ConfigError(message.str());
  }
  if (min_points < 1) {
    throw ConfigError("match: 'height_range.min_points' must be >= 1, got " +
                      std::to_string(min_points));
  }
}

HeightRangeEstimate EstimateHeightRange(const std::vector<double>& heights_m,
                                        const HeightRangeOptions& options) {
  options.Check();
  std::vector<double> sorted;
  sorted.reserve(heights_m.size());
  for (double height : heights_m) {
    if (std::isfinite(height)) sorted.push_back(height);
  }
  if (static_cast<int>(sorted.size()) < options.min_points) {
    throw InputError(
        "match: too few triangulated tie points to estimate the height range; "
        "give it with --height-range MIN MAX (tie_points=" +
        std::to_string(sorted.size()) + ", expected >= " + std::to_string(options.min_points) +
        ")");
  }
  std::sort(sorted.begin(), sorted.end());
  HeightRangeEstimate estimate;
  estimate.num_points = static_cast<int>(sorted.size());
  estimate.low_percentile_m = Percentile(sorted, options.low_percentile);
  estimate.high_percentile_m = Percentile(sorted, options.high_percentile);
  estimate.min_m = estimate.low_percentile_m - options.bottom_margin_m;
  estimate.top_margin_m = std::max(
      options.top_margin_min_m,
      options.top_margin_fraction * (estimate.high_percentile_m - estimate.low_percentile_m));
  estimate.max_m = estimate.high_percentile_m + estimate.top_margin_m;
  return estimate;
}

}  // namespace eogs::match
