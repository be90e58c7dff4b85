// Deterministic parallel scatter from the rows of one raster into another (the adjoints of the
// bilinear lookups of the shadow map and of the view-consistency reprojection). The source rows
// are cut into a fixed number of bands (independent of the thread count); bands whose target row
// spans do not intersect run concurrently, in phases chosen greedily in band order. Every target
// pixel therefore receives its contributions in an order fixed by the data alone: the result does
// not depend on the thread count or on scheduling.
#pragma once

#include "util/parallel.h"

#include <algorithm>
#include <climits>
#include <utility>
#include <vector>

namespace eogs::train {

// `target_span(y)` -> std::pair<int, int>: the lowest and highest target row that source row y
// may write (an empty row may return {INT_MAX, INT_MIN}); `scatter(y0, y1)` scatters the source
// rows [y0, y1). `num_bands` is a fixed choice of the caller (8 keeps 2–4 threads busy).
template <typename TargetSpan, typename Scatter>
void BandedParallelScatter(int rows,
                           const TargetSpan& target_span,
                           const Scatter& scatter,
                           int num_bands = 8) {
  if (rows <= 0) return;
  num_bands = std::clamp(num_bands, 1, rows);
  const int band_rows = (rows + num_bands - 1) / num_bands;
  num_bands = (rows + band_rows - 1) / band_rows;
  std::vector<std::pair<int, int>> span(num_bands, {INT_MAX, INT_MIN});
  util::ParallelFor(num_bands, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      const int y1 = std::min(rows, static_cast<int>(b + 1) * band_rows);
      for (int y = static_cast<int>(b) * band_rows; y < y1; ++y) {
        const std::pair<int, int> s = target_span(y);
        span[b].first = std::min(span[b].first, s.first);
        span[b].second = std::max(span[b].second, s.second);
      }
    }
  });
  // Greedy phases: a band joins the first phase none of whose bands its span intersects.
  std::vector<std::vector<int>> phases;
  for (int b = 0; b < num_bands; ++b) {
    std::size_t p = 0;
    for (; p < phases.size(); ++p) {
      const bool clash = std::any_of(phases[p].begin(), phases[p].end(), [&](int other) {
        return span[b].first <= span[other].second && span[other].first <= span[b].second;
      });
      if (!clash) break;
    }
    if (p == phases.size()) phases.emplace_back();
    phases[p].push_back(b);
  }
  for (const std::vector<int>& phase : phases) {
    util::ParallelFor(phase.size(), 1, [&](std::size_t i0, std::size_t i1) {
      for (std::size_t i = i0; i < i1; ++i) {
        const int y0 = phase[i] * band_rows;
        scatter(y0, std::min(rows, y0 + band_rows));
      }
    });
  }
}

}  // namespace eogs::train
