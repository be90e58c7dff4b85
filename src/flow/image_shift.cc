#include "flow/image_shift.h"

#include "util/check.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <utility>
#include <vector>

namespace eogs::flow {
namespace {

// Channel mean of a [C, H, W] image as one [H, W] plane.
std::vector<float> Gray(const util::ImageF& image) {
  const std::size_t n = image.plane_size();
  std::vector<float> gray(image.plane(0), image.plane(0) + n);
  for (int c = 1; c < image.channels(); ++c) {
    const float* p = image.plane(c);
    for (std::size_t i = 0; i < n; ++i) gray[i] += p[i];
  }
  const float inv = 1.0f / static_cast<float>(image.channels());
  for (float& g : gray) g *= inv;
  return gray;
}

// The values of the given ranks (0 = smallest) among the finite values of all `sets` together,
// exactly as selecting them from the sorted concatenation, without sorting or copying it: a
// histogram of 4096 bins between the extremes finds the bin of each rank, and a selection among
// the values of that bin gives the value. `ranks` must be < the number of finite values.
template <std::size_t kRanks>
std::array<float, kRanks> ValuesAtRanks(std::initializer_list<const std::vector<float>*> sets,
                                        const std::array<std::size_t, kRanks>& ranks) {
  float lo = INFINITY, hi = -INFINITY;
  for (const auto* v : sets)
    for (float x : *v)
      if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
  std::array<float, kRanks> out;
  if (!(hi > lo)) {
    out.fill(lo);
    return out;
  }
  constexpr int kBins = 4096;
  const double scale = kBins / (static_cast<double>(hi) - lo);
  const auto bin_of = [&](float x) {
    return std::min(kBins - 1, static_cast<int>((static_cast<double>(x) - lo) * scale));
  };
  std::vector<std::size_t> count(kBins, 0);
  for (const auto* v : sets)
    for (float x : *v)
      if (std::isfinite(x)) ++count[bin_of(x)];
  std::array<int, kRanks> bin{};
  std::array<std::size_t, kRanks> below{};  // values in the bins before bin[r]
  for (std::size_t r = 0; r < kRanks; ++r) {
    while (below[r] + count[bin[r]] <= ranks[r]) below[r] += count[bin[r]++];
  }
  std::array<std::vector<float>, kRanks> in_bin;
  for (std::size_t r = 0; r < kRanks; ++r) in_bin[r].reserve(count[bin[r]]);
  for (const auto* v : sets)
    for (float x : *v) {
      if (!std::isfinite(x)) continue;
      const int b = bin_of(x);
      for (std::size_t r = 0; r < kRanks; ++r)
        if (b == bin[r]) in_bin[r].push_back(x);
    }
  for (std::size_t r = 0; r < kRanks; ++r) {
    const auto k = static_cast<std::ptrdiff_t>(ranks[r] - below[r]);
    std::nth_element(in_bin[r].begin(), in_bin[r].begin() + k, in_bin[r].end());
    out[r] = in_bin[r][static_cast<std::size_t>(k)];
  }
  return out;
}

// Rank of fraction q among n sorted values: floor(q·(n − 1)).
std::size_t RankOf(double q, std::size_t n) {
  return static_cast<std::size_t>(q * static_cast<double>(n - 1));
}

// Value at fraction q of the sorted (finite) values; 0 for none.
float Quantile(const std::vector<float>& values, double q) {
  if (values.empty()) return 0.0f;
  return ValuesAtRanks<1>({&values}, {RankOf(q, values.size())})[0];
}

// The values at fractions q_low and q_high of the sorted finite values of a and b together.
std::pair<float, float> JointQuantiles(const std::vector<float>& a,
                                       const std::vector<float>& b,
                                       double q_low,
                                       double q_high) {
  std::size_t n = 0;
  for (const auto* v : {&a, &b})
    for (float x : *v) n += std::isfinite(x);
  if (n == 0) return {0.0f, 0.0f};
  const auto q = ValuesAtRanks<2>({&a, &b}, {RankOf(q_low, n), RankOf(q_high, n)});
  return {q[0], q[1]};
}

cv::Mat ToEightBit(const std::vector<float>& gray, int h, int w, float low, float high) {
  cv::Mat out(h, w, CV_8UC1);
  const float scale = 255.0f / (high - low);
  for (int y = 0; y < h; ++y) {
    auto* row = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      const float g = gray[static_cast<std::size_t>(y) * w + x];
      const float v = std::isfinite(g) ? (g - low) * scale : 0.0f;
      // std::lround of a value in [0, 255]: exact in double, without the library call.
      row[x] = static_cast<std::uint8_t>(static_cast<double>(std::clamp(v, 0.0f, 255.0f)) + 0.5);
    }
  }
  return out;
}

// Weighted median (the smallest value whose cumulative weight reaches half the total) or
// weighted mean of `flow`; `weights` empty means unit weights.
double Reduce(const std::vector<float>& flow,
              const std::vector<float>& weights,
              ShiftReduction reduction) {
  if (weights.empty()) {
    if (reduction == ShiftReduction::kMedian)  // the value of rank (n − 1)/2
      return ValuesAtRanks<1>({&flow}, {(flow.size() - 1) / 2})[0];
    double sum = 0;
    for (float v : flow) sum += v;
    return sum / static_cast<double>(flow.size());
  }
  std::vector<std::pair<float, float>> values(flow.size());
  for (std::size_t i = 0; i < flow.size(); ++i) values[i] = {flow[i], weights[i]};
  double total = 0;
  for (const auto& [v, wt] : values) total += wt;
  if (reduction == ShiftReduction::kMean) {
    double sum = 0;
    for (const auto& [v, wt] : values) sum += static_cast<double>(v) * wt;
    return sum / total;
  }
  std::sort(values.begin(), values.end());
  double cumulative = 0;
  for (const auto& [v, wt] : values) {
    cumulative += wt;
    if (cumulative >= 0.5 * total) return v;
  }
  return values.back().first;
}

int OpenCvPreset(DisPreset preset) {
  switch (preset) {
    case DisPreset::kUltrafast:
      return cv::DISOpticalFlow::PRESET_ULTRAFAST;
    case DisPreset::kFast:
      return cv::DISOpticalFlow::PRESET_FAST;
    default:
      return cv::DISOpticalFlow::PRESET_MEDIUM;
  }
}

// Every step-th pixel of every step-th row of a [h, w] plane.
std::vector<float> Subsample(const std::vector<float>& plane, int h, int w, int step) {
  std::vector<float> out;
  out.reserve(static_cast<std::size_t>((h + step - 1) / step) * ((w + step - 1) / step));
  for (int y = 0; y < h; y += step)
    for (int x = 0; x < w; x += step) out.push_back(plane[static_cast<std::size_t>(y) * w + x]);
  return out;
}

ImageShift EstimateByDis(const std::vector<float>& obs,
                         const std::vector<float>& ren,
                         int h,
                         int w,
                         const ShiftOptions& options,
                         const util::ImageF* weights) {
  ImageShift shift;
  // The 8-bit stretch needs only approximate percentiles: those of a quarter of the pixels.
  const auto [low, high] =
      JointQuantiles(Subsample(obs, h, w, 2), Subsample(ren, h, w, 2), 0.005, 0.995);
  if (!(high > low)) return shift;  // constant images: no texture, no shift
  const cv::Mat obs8 = ToEightBit(obs, h, w, low, high);
  const cv::Mat ren8 = ToEightBit(ren, h, w, low, high);
  cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(OpenCvPreset(options.dis_preset));
  if (options.dis_refinement_iterations >= 0)
    dis->setVariationalRefinementIterations(options.dis_refinement_iterations);
  cv::Mat flow;  // CV_32FC2: obs(p) ≈ ren(p + flow(p))
  dis->calc(obs8, ren8, flow);
  // DIS estimates the field on its finest pyramid level (scale s: 1 for medium, 2 for fast and
  // ultrafast) and returns it upsampled 2^s times, so every 2^s-th pixel per axis carries the
  // estimate; the reduction reads only those.
  const int step = 1 << std::max(0, dis->getFinestScale());
  const std::size_t capacity = static_cast<std::size_t>(h / step + 1) * (w / step + 1);
  std::vector<float> fx, fy, wts;  // the flow of the usable pixels and their weights
  fx.reserve(capacity);
  fy.reserve(capacity);
  if (weights) wts.reserve(capacity);
  const int b = options.border_px;
  for (int y = b; y < h - b; y += step) {
    const auto* row = flow.ptr<cv::Vec2f>(y);
    for (int x = b; x < w - b; x += step) {
      const float wt = weights ? weights->at(0, y, x) : 1.0f;
      if (!(wt > 0) || !std::isfinite(row[x][0]) || !std::isfinite(row[x][1])) continue;
      fx.push_back(row[x][0]);
      fy.push_back(row[x][1]);
      if (weights) wts.push_back(wt);
    }
  }
  if (fx.empty()) return shift;
  shift.num_pixels = static_cast<std::int64_t>(fx.size());
  shift.dx_px = Reduce(fx, wts, options.reduction);
  shift.dy_px = Reduce(fy, wts, options.reduction);
  std::vector<float> deviation(fx.size());
  for (std::size_t i = 0; i < fx.size(); ++i)
    deviation[i] =
        static_cast<float>(std::abs(fx[i] - shift.dx_px) + std::abs(fy[i] - shift.dy_px));
  shift.spread_px = Quantile(deviation, 0.5);
  shift.response = 1.0;
  return shift;
}

cv::Mat ToMat(const std::vector<float>& gray, int h, int w) {
  cv::Mat m(h, w, CV_64FC1);
  for (int y = 0; y < h; ++y) {
    auto* row = m.ptr<double>(y);
    for (int x = 0; x < w; ++x) {
      const float g = gray[static_cast<std::size_t>(y) * w + x];
      row[x] = std::isfinite(g) ? g : 0.0;
    }
  }
  return m;
}

ImageShift EstimateByPhaseCorrelation(const std::vector<float>& obs,
                                      const std::vector<float>& ren,
                                      int h,
                                      int w) {
  ImageShift shift;
  const cv::Mat a = ToMat(obs, h, w), b = ToMat(ren, h, w);
  cv::Mat window;
  cv::createHanningWindow(window, a.size(), CV_64F);
  // phaseCorrelate(a, b) is the translation t with b(p) ≈ a(p − t); obs(p) ≈ ren(p + Δ̄) means
  // ren(p) ≈ obs(p − Δ̄), so t = Δ̄.
  double response = 0;
  const cv::Point2d t = cv::phaseCorrelate(a, b, window, &response);
  shift.dx_px = t.x;
  shift.dy_px = t.y;
  shift.response = response;
  shift.num_pixels = static_cast<std::int64_t>(h) * w;
  return shift;
}

// Global translation by the enhanced correlation coefficient (Evangelidis & Psarakis 2008,
// cv::findTransformECC with MOTION_TRANSLATION): the t maximising the zero-mean normalised
// correlation of obs(p) and ren(p + t), so invariant to a gain and offset between the two, over
// the pixels inside the border (and of positive weight). Coarse to fine on a pyramid (levels
// while the smaller side stays >= 96 px, at most 3 below full resolution), so that shifts of
// several pixels converge; t = Δ̄ by findTransformECC's convention input(warp(p)) ≈ template(p).
ImageShift EstimateByEcc(const std::vector<float>& obs,
                         const std::vector<float>& ren,
                         int h,
                         int w,
                         const ShiftOptions& options,
                         const util::ImageF* weights) {
  ImageShift shift;
  cv::Mat obs_m(h, w, CV_32FC1), ren_m(h, w, CV_32FC1), mask(h, w, CV_8UC1, cv::Scalar(0));
  const int b = options.border_px;
  for (int y = 0; y < h; ++y) {
    auto* o = obs_m.ptr<float>(y);
    auto* r = ren_m.ptr<float>(y);
    auto* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const bool finite = std::isfinite(obs[i]) && std::isfinite(ren[i]);
      o[x] = std::isfinite(obs[i]) ? obs[i] : 0.0f;
      r[x] = std::isfinite(ren[i]) ? ren[i] : 0.0f;
      const bool inside = y >= b && y < h - b && x >= b && x < w - b;
      const float wt = weights ? weights->at(0, y, x) : 1.0f;
      if (finite && inside && wt > 0) {
        m[x] = 255;
        ++shift.num_pixels;
      }
    }
  }
  if (shift.num_pixels == 0) return shift;
  std::vector<cv::Mat> obs_pyr{obs_m}, ren_pyr{ren_m}, mask_pyr{mask};
  while (obs_pyr.size() < 4 && std::min(obs_pyr.back().rows, obs_pyr.back().cols) >= 192) {
    cv::Mat o, r, m;
    cv::pyrDown(obs_pyr.back(), o);
    cv::pyrDown(ren_pyr.back(), r);
    // A coarse pixel is usable only where its whole footprint was.
    cv::resize(mask_pyr.back(), m, o.size(), 0, 0, cv::INTER_NEAREST);
    cv::erode(m, m, cv::Mat());
    obs_pyr.push_back(o);
    ren_pyr.push_back(r);
    mask_pyr.push_back(m);
  }
  cv::Mat warp = cv::Mat::eye(2, 3, CV_32F);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-4);
  try {
    for (int level = static_cast<int>(obs_pyr.size()) - 1; level >= 0; --level) {
      shift.response = cv::findTransformECC(obs_pyr[level],
                                            ren_pyr[level],
                                            warp,
                                            cv::MOTION_TRANSLATION,
                                            criteria,
                                            mask_pyr[level],
                                            /*gaussFiltSize=*/level > 0 ? 3 : 1);
      if (level > 0) {
        // pyrDown samples every second pixel (p_{l−1} = 2·p_l): a translation t_l at level l
        // is 2·t_l at level l − 1.
        warp.at<float>(0, 2) *= 2.0f;
        warp.at<float>(1, 2) *= 2.0f;
      }
    }
  } catch (const cv::Exception&) {
    // No convergence (e.g. textureless pair): nothing usable.
    shift.num_pixels = 0;
    return shift;
  }
  shift.dx_px = warp.at<float>(0, 2);
  shift.dy_px = warp.at<float>(1, 2);
  return shift;
}

// Per-axis taps of a constant shift with border clamping: output index i reads
// (1 − f)·in[i0] + f·in[i1] with the coordinate clamp(i + shift, 0, size − 1).
struct AxisTaps {
  std::vector<int> i0, i1;
  std::vector<float> frac;
};

AxisTaps MakeAxisTaps(int size, double shift) {
  AxisTaps t;
  t.i0.resize(size);
  t.i1.resize(size);
  t.frac.resize(size);
  for (int i = 0; i < size; ++i) {
    const double p = std::clamp(i + shift, 0.0, size - 1.0);
    const double f = std::floor(p);
    t.i0[i] = static_cast<int>(f);
    t.i1[i] = std::min(t.i0[i] + 1, size - 1);
    t.frac[i] = static_cast<float>(p - f);
  }
  return t;
}

}  // namespace

ImageShift EstimateImageShift(const util::ImageF& observation,
                              const util::ImageF& render,
                              const ShiftOptions& options,
                              const util::ImageF* weights) {
  EOGS_CHECK(observation.height() == render.height() && observation.width() == render.width())
      << "observation and render must have the same raster";
  EOGS_CHECK(observation.channels() >= 1 && render.channels() >= 1);
  EOGS_CHECK(!weights || (weights->channels() == 1 && weights->height() == observation.height() &&
                          weights->width() == observation.width()))
      << "weights must be [1, H, W]";
  EOGS_CHECK(options.border_px >= 0);
  const int h = observation.height(), w = observation.width();
  const std::vector<float> obs = Gray(observation);
  const std::vector<float> ren = Gray(render);
  ImageShift shift;
  switch (options.estimator) {
    case ShiftEstimator::kPhaseCorrelate:
      shift = EstimateByPhaseCorrelation(obs, ren, h, w);
      break;
    case ShiftEstimator::kEcc:
      shift = EstimateByEcc(obs, ren, h, w, options, weights);
      break;
    case ShiftEstimator::kDis:
      shift = EstimateByDis(obs, ren, h, w, options, weights);
      break;
  }
  shift.magnitude_px = 0.5 * (std::abs(shift.dx_px) + std::abs(shift.dy_px));
  shift.accepted = shift.num_pixels > 0 && std::isfinite(shift.magnitude_px) &&
                   shift.magnitude_px < options.max_shift_px;
  return shift;
}

util::ImageF ApplyImageShift(const util::ImageF& image, double dx_px, double dy_px) {
  const int h = image.height(), w = image.width();
  util::ImageF out(image.channels(), h, w);
  if (h == 0 || w == 0) return out;
  const AxisTaps tx = MakeAxisTaps(w, dx_px), ty = MakeAxisTaps(h, dy_px);
  for (int c = 0; c < image.channels(); ++c) {
    const float* in = image.plane(c);
    float* o = out.plane(c);
    for (int y = 0; y < h; ++y) {
      const float* r0 = in + static_cast<std::size_t>(ty.i0[y]) * w;
      const float* r1 = in + static_cast<std::size_t>(ty.i1[y]) * w;
      const float fy = ty.frac[y];
      float* orow = o + static_cast<std::size_t>(y) * w;
      for (int x = 0; x < w; ++x) {
        const float fx = tx.frac[x];
        const float top = (1.0f - fx) * r0[tx.i0[x]] + fx * r0[tx.i1[x]];
        const float bottom = (1.0f - fx) * r1[tx.i0[x]] + fx * r1[tx.i1[x]];
        orow[x] = (1.0f - fy) * top + fy * bottom;
      }
    }
  }
  return out;
}

void ApplyImageShiftBackward(const util::ImageF& dL_dout,
                             double dx_px,
                             double dy_px,
                             util::ImageF* dL_dimage) {
  EOGS_CHECK(dL_dimage->channels() == dL_dout.channels() &&
             dL_dimage->height() == dL_dout.height() && dL_dimage->width() == dL_dout.width())
      << "dL_dimage must be shaped like dL_dout";
  const int h = dL_dout.height(), w = dL_dout.width();
  if (h == 0 || w == 0) return;
  const AxisTaps tx = MakeAxisTaps(w, dx_px), ty = MakeAxisTaps(h, dy_px);
  for (int c = 0; c < dL_dout.channels(); ++c) {
    const float* g = dL_dout.plane(c);
    float* d = dL_dimage->plane(c);
    for (int y = 0; y < h; ++y) {
      float* r0 = d + static_cast<std::size_t>(ty.i0[y]) * w;
      float* r1 = d + static_cast<std::size_t>(ty.i1[y]) * w;
      const float fy = ty.frac[y];
      const float* grow = g + static_cast<std::size_t>(y) * w;
      for (int x = 0; x < w; ++x) {
        const float fx = tx.frac[x];
        const float top = (1.0f - fy) * grow[x];
        const float bottom = fy * grow[x];
        r0[tx.i0[x]] += (1.0f - fx) * top;
        r0[tx.i1[x]] += fx * top;
        r1[tx.i0[x]] += (1.0f - fx) * bottom;
        r1[tx.i1[x]] += fx * bottom;
      }
    }
  }
}

std::optional<ShiftEstimator> ShiftEstimatorFromName(const std::string& name) {
  if (name == "dis") return ShiftEstimator::kDis;
  if (name == "phase_correlate") return ShiftEstimator::kPhaseCorrelate;
  if (name == "ecc") return ShiftEstimator::kEcc;
  return std::nullopt;
}

std::optional<DisPreset> DisPresetFromName(const std::string& name) {
  if (name == "ultrafast") return DisPreset::kUltrafast;
  if (name == "fast") return DisPreset::kFast;
  if (name == "medium") return DisPreset::kMedium;
  return std::nullopt;
}

std::optional<ShiftReduction> ShiftReductionFromName(const std::string& name) {
  if (name == "median") return ShiftReduction::kMedian;
  if (name == "mean") return ShiftReduction::kMean;
  return std::nullopt;
}

}  // namespace eogs::flow
