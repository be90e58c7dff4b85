// Error statistics of a DSM against its truth, in metres, over the finite errors only.
#pragma once

#include <vector>

namespace eogs::eval {

struct ErrorStatistics {
  long count = 0;          // finite errors used
  double mae_m = 0.0;      // mean |e|
  double rmse_m = 0.0;     // sqrt(mean e²)
  double mean_m = 0.0;     // mean signed e (prediction − truth)
  double median_m = 0.0;   // median of e (signed)
  double nmad_m = 0.0;     // 1.4826 · median(|e − median(e)|)
  double p95_abs_m = 0.0;  // 95th percentile of |e| (linear interpolation, numpy's default)
  double max_abs_m = 0.0;  // max |e|
};

// Statistics of `errors` (prediction − truth, metres); NaN/inf entries are ignored. All fields
// are NaN (count 0) when no entry is finite.
ErrorStatistics ComputeErrorStatistics(const std::vector<double>& errors);

// q-th quantile (0 <= q <= 1) of `values` by linear interpolation between order statistics
// (numpy.percentile's default); `values` must be non-empty and is reordered.
double Quantile(std::vector<double>& values, double q);

}  // namespace eogs::eval
