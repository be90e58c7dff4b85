#include "eval/registration.h"

#include "util/error.h"
#include "util/parallel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace eogs::eval {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Mean of the finite values, 0 when none: subtracted before the one-pass sums so that large
// absolute heights (mountains) do not cost precision.
double FiniteMean(const util::ImageF& image) {
  double sum = 0.0;
  long count = 0;
  for (const float v : image.data()) {
    if (std::isfinite(v)) {
      sum += v;
      ++count;
    }
  }
  return count > 0 ? sum / static_cast<double>(count) : 0.0;
}

double NccCentred(const util::ImageF& truth,
                  const util::ImageF& prediction,
                  PixelShift shift,
                  double truth_centre,
                  double prediction_centre) {
  const int height = truth.height();
  const int width = truth.width();
  double su = 0.0, sv = 0.0, suu = 0.0, svv = 0.0, suv = 0.0;
  long count = 0;
  const int row_begin = std::max(0, -shift.dy);
  const int row_end = std::min(height, prediction.height() - shift.dy);
  const int col_begin = std::max(0, -shift.dx);
  const int col_end = std::min(width, prediction.width() - shift.dx);
  for (int r = row_begin; r < row_end; ++r) {
    const float* t = truth.plane(0) + static_cast<std::size_t>(r) * width;
    const float* p = prediction.plane(0) +
                     static_cast<std::size_t>(r + shift.dy) * prediction.width() + shift.dx;
    for (int c = col_begin; c < col_end; ++c) {
      const float tu = t[c];
      const float pv = p[c];
      if (!std::isfinite(tu) || !std::isfinite(pv)) continue;
      const double u = tu - truth_centre;
      const double v = pv - prediction_centre;
      su += u;
      sv += v;
      suu += u * u;
      svv += v * v;
      suv += u * v;
      ++count;
    }
  }
  if (count < 2) return std::numeric_limits<double>::quiet_NaN();
  const double n = static_cast<double>(count);
  const double var_u = suu / n - (su / n) * (su / n);
  const double var_v = svv / n - (sv / n) * (sv / n);
  const double cov = suv / n - (su / n) * (sv / n);
  if (!(var_u > 0.0) || !(var_v > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return cov / std::sqrt(var_u * var_v);
}

// Exhaustive search of the window `centre` ± radius, clamped to ±bound (bound < 0: no bound).
ShiftSearchResult SearchWindow(const util::ImageF& truth,
                               const util::ImageF& prediction,
                               PixelShift centre,
                               int radius,
                               int bound) {
  const double truth_centre = FiniteMean(truth);
  const double prediction_centre = FiniteMean(prediction);
  std::vector<PixelShift> candidates;  // scan order: dy outer, dx inner (ties keep the first)
  for (int dy = centre.dy - radius; dy <= centre.dy + radius; ++dy) {
    for (int dx = centre.dx - radius; dx <= centre.dx + radius; ++dx) {
      if (bound >= 0 && (std::abs(dx) > bound || std::abs(dy) > bound)) continue;
      candidates.push_back({dx, dy});
    }
  }
  std::vector<double> scores(candidates.size(), std::numeric_limits<double>::quiet_NaN());
  util::ParallelFor(candidates.size(), 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      scores[i] = NccCentred(truth, prediction, candidates[i], truth_centre, prediction_centre);
    }
  });
  ShiftSearchResult result;
  result.shift = centre;
  if (bound >= 0) {
    result.shift.dx = std::clamp(centre.dx, -bound, bound);
    result.shift.dy = std::clamp(centre.dy, -bound, bound);
  }
  result.ncc = std::numeric_limits<double>::quiet_NaN();
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (scores[i] > best) {  // NaN never wins
      best = scores[i];
      result.shift = candidates[i];
      result.ncc = scores[i];
    }
  }
  return result;
}

ShiftSearchResult FindShiftRecursive(const util::ImageF& truth,
                                     const util::ImageF& prediction,
                                     const ShiftSearchOptions& options,
                                     int scale) {
  PixelShift centre;
  int levels = 0;
  if (std::min(truth.height(), truth.width()) > options.min_pyramid_size_px) {
    const ShiftSearchResult coarse = FindShiftRecursive(
        Downsample2xNanMean(truth), Downsample2xNanMean(prediction), options, scale * 2);
    centre = {coarse.shift.dx * 2, coarse.shift.dy * 2};
    levels = coarse.levels + 1;
  }
  const int bound = options.max_shift_px < 0 ? -1 : options.max_shift_px / scale;
  ShiftSearchResult result =
      SearchWindow(truth, prediction, centre, options.search_radius_px, bound);
  result.levels = levels;
  return result;
}

}  // namespace

void ShiftSearchOptions::Check() const {
  if (search_radius_px < 1) {
    throw ConfigError("eval: the shift search radius must be >= 1 px (search_radius_px=" +
                      std::to_string(search_radius_px) + ")");
  }
  if (min_pyramid_size_px < 8) {
    throw ConfigError("eval: the pyramid's smallest side must be >= 8 px (min_pyramid_size_px=" +
                      std::to_string(min_pyramid_size_px) + ")");
  }
  if (max_shift_px < -1) {
    throw ConfigError("eval: the largest shift must be >= 0 px, or -1 for no bound (max_shift_px=" +
                      std::to_string(max_shift_px) + ")");
  }
}

util::ImageF Downsample2xNanMean(const util::ImageF& image) {
  const int height = image.height();
  const int width = image.width();
  util::ImageF out(1, (height + 1) / 2, (width + 1) / 2, kNaN);
  for (int r = 0; r < out.height(); ++r) {
    for (int c = 0; c < out.width(); ++c) {
      double sum = 0.0;
      int count = 0;
      for (int y = 2 * r; y < std::min(2 * r + 2, height); ++y) {
        for (int x = 2 * c; x < std::min(2 * c + 2, width); ++x) {
          const float v = image.at(0, y, x);
          if (std::isfinite(v)) {
            sum += v;
            ++count;
          }
        }
      }
      if (count > 0) out.at(0, r, c) = static_cast<float>(sum / count);
    }
  }
  return out;
}

double NanAwareNcc(const util::ImageF& truth, const util::ImageF& prediction, PixelShift shift) {
  return NccCentred(truth, prediction, shift, FiniteMean(truth), FiniteMean(prediction));
}

ShiftSearchResult FindShiftNcc(const util::ImageF& truth,
                               const util::ImageF& prediction,
                               const ShiftSearchOptions& options) {
  options.Check();
  EOGS_CHECK(truth.channels() == 1 && prediction.channels() == 1);
  EOGS_CHECK(truth.height() == prediction.height() && truth.width() == prediction.width());
  return FindShiftRecursive(truth, prediction, options, 1);
}

util::ImageF ApplyShift(const util::ImageF& prediction, PixelShift shift) {
  util::ImageF out(1, prediction.height(), prediction.width(), kNaN);
  for (int r = 0; r < out.height(); ++r) {
    const int src_r = r + shift.dy;
    if (src_r < 0 || src_r >= prediction.height()) continue;
    for (int c = 0; c < out.width(); ++c) {
      const int src_c = c + shift.dx;
      if (src_c < 0 || src_c >= prediction.width()) continue;
      out.at(0, r, c) = prediction.at(0, src_r, src_c);
    }
  }
  return out;
}

double MeanVerticalOffset(const util::ImageF& truth, const util::ImageF& prediction) {
  EOGS_CHECK(truth.data().size() == prediction.data().size());
  double sum = 0.0;
  long count = 0;
  for (std::size_t i = 0; i < truth.data().size(); ++i) {
    const float t = truth.data()[i];
    const float p = prediction.data()[i];
    if (std::isfinite(t) && std::isfinite(p)) {
      sum += static_cast<double>(t) - static_cast<double>(p);
      ++count;
    }
  }
  return count > 0 ? sum / static_cast<double>(count) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace eogs::eval
