// Central finite differences for the train tests: perturbs every entry of a double buffer by
// ±h and compares (f(x + h) − f(x − h)) / 2h with the analytic gradient.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <vector>

namespace eogs::train::testing {

// Checks analytic[i] against the central difference of f w.r.t. values[i], for every i.
inline void ExpectGradientMatches(std::vector<double>* values,
                                  const std::vector<double>& analytic,
                                  const std::function<double()>& f,
                                  double h = 1e-6,
                                  double tolerance = 1e-6,
                                  const char* what = "") {
  ASSERT_EQ(values->size(), analytic.size()) << what;
  for (std::size_t i = 0; i < values->size(); ++i) {
    const double saved = (*values)[i];
    (*values)[i] = saved + h;
    const double plus = f();
    (*values)[i] = saved - h;
    const double minus = f();
    (*values)[i] = saved;
    const double numeric = (plus - minus) / (2 * h);
    EXPECT_NEAR(analytic[i], numeric, tolerance * (1 + std::abs(numeric)))
        << what << " entry " << i;
  }
}

// Uniform random values in [lo, hi), seeded.
inline std::vector<double> RandomValues(std::size_t n, double lo, double hi, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> dist(lo, hi);
  std::vector<double> v(n);
  for (double& x : v) x = dist(rng);
  return v;
}

}  // namespace eogs::train::testing
