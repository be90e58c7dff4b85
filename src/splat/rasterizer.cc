#include "splat/rasterizer.h"

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#define EOGS_SPLAT_AVX2 1
#if defined(__AVX512F__) && defined(__AVX512DQ__)
#define EOGS_SPLAT_AVX512 1
#endif
#endif

#include "camera/pixel_convention.h"
#include "util/check.h"
#include "util/error.h"
#include "util/parallel.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

namespace eogs::splat {
namespace {

// One projected Gaussian as the tile kernels read it: one cache line.
struct alignas(64) Splat2D {
  float mean_x, mean_y;               // pixels
  float conic_a, conic_b, conic_c;    // Σ₂⁻¹ = [[a, b], [b, c]], px⁻²
  float opacity;                      // o = sigmoid(logit)
  float q_cut;                        // contributes only where dᵀΣ₂⁻¹d ≤ q_cut
  std::int32_t y_min, y_max;          // pixel rows of the binning box (inclusive)
  float channel[kMaxFeatureDim + 1];  // activated features, then altitude (m)
};
static_assert(sizeof(Splat2D) == 64);

struct TileEntry {
  std::uint32_t gaussian;  // index into the model
  std::uint32_t pair;      // gradient slot (Gaussian-major pair index)
};

// Per-pair gradient slot layout: dL/d(mean_x, mean_y, conic a, b, c, opacity, channels...).
constexpr int kSlotMeanX = 0, kSlotConicA = 2, kSlotOpacity = 5, kSlotChannels = 6;
int SlotSize(int num_channels) { return kSlotChannels + num_channels; }

}  // namespace

struct RenderState::Impl {
  int width = 0, height = 0, tile_size = 0, tiles_x = 0, tiles_y = 0, feature_dim = 0;
  int rendered_features = 0;  // feature channels composited: feature_dim, or 0 (altitude_only)
  RasterKernel kernel = RasterKernel::kScalar;
  std::vector<Splat2D> splats;             // [N]
  std::vector<std::int32_t> tile_box;      // [N, 4] tx0, ty0, tx1, ty1 inclusive; empty: tx1 < tx0
  std::vector<std::uint32_t> pair_offset;  // [N + 1] first gradient slot of each Gaussian
  std::vector<std::uint32_t> order;        // visible Gaussians, highest altitude first
  std::vector<std::uint32_t> tile_begin;   // [tiles + 1] range of each tile in `entries`
  std::vector<TileEntry> entries;          // [pairs] per tile, front to back
  std::vector<float> final_transmittance;  // [tiles, tile_size²]
  std::vector<std::uint32_t> num_composited;     // [tiles, tile_size²] length of composited prefix
  std::vector<std::int64_t> tile_contributions;  // [tiles]
  mutable std::vector<float> pair_grads;         // [pairs, slot] backward scratch
  std::vector<std::uint64_t> sort_keys, sort_scratch;  // radix sort scratch
  std::vector<std::uint32_t> bin_counts;  // [chunks, tiles] binning counts, then cursors
  std::vector<float> altitude;            // [N] scratch
  std::vector<double> conic_opacity;  // [N, 4] Σ₂⁻¹ (a, b, c) and o in double, for the backward
};

RenderState::RenderState() : impl_(std::make_unique<Impl>()) {}
RenderState::~RenderState() = default;
RenderState::RenderState(RenderState&&) noexcept = default;
RenderState& RenderState::operator=(RenderState&&) noexcept = default;

bool RasterKernelAvailable(RasterKernel kernel) {
  switch (kernel) {
    case RasterKernel::kAvx512:
#ifdef EOGS_SPLAT_AVX512
      return true;
#else
      return false;
#endif
    case RasterKernel::kAvx2:
#ifdef EOGS_SPLAT_AVX2
      return true;
#else
      return false;
#endif
    default:
      return true;
  }
}

void RenderSettings::Check(int feature_dim) const {
  if (feature_dim < 1 || feature_dim > kMaxFeatureDim) {
    throw ConfigError("splat: feature dimension must be in [1, " + std::to_string(kMaxFeatureDim) +
                      "] (feature_dim=" + std::to_string(feature_dim) + ")");
  }
  if (static_cast<int>(background.size()) != feature_dim) {
    throw ConfigError("splat: background needs one value per feature channel (background.size=" +
                      std::to_string(background.size()) +
                      ", feature_dim=" + std::to_string(feature_dim) + ")");
  }
  if (tile_size != 8 && tile_size != 16) {
    throw ConfigError("splat: tile_size must be 8 or 16 (tile_size=" + std::to_string(tile_size) +
                      ")");
  }
  if (kernel != RasterKernel::kScalar && tile_size != 8) {
    throw ConfigError("splat: the vectorized kernels need tile_size 8 (tile_size=" +
                      std::to_string(tile_size) + ")");
  }
  if (!RasterKernelAvailable(kernel)) {
    throw ConfigError("splat: this build has no such vectorized kernel (kernel=" +
                      std::to_string(static_cast<int>(kernel)) + "); use kVectorized");
  }
}

namespace {

// ---------------------------------------------------------------------------------------------
// Projection of one Gaussian (double precision; shared by forward and backward).

using Matrix23d = Eigen::Matrix<double, 2, 3>;

// J = diag(W/2, H/2)·A[0:2, :]: pixels per world unit (EWA splatting with an affine camera,
// whose Jacobian is constant).
Matrix23d ScreenJacobian(const camera::AffineCamera& camera) {
  Matrix23d j;
  j.row(0) = camera.A.row(0) * camera::PixelsPerNormalizedUnit(camera.width);
  j.row(1) = camera.A.row(1) * camera::PixelsPerNormalizedUnit(camera.height);
  return j;
}

struct Projected {
  bool valid = false;
  Eigen::Vector3d uva;  // (u, v, a)
  Eigen::Vector2d mean_px;
  Eigen::Matrix2d cov2;   // dilated screen covariance, px²
  Eigen::Matrix2d conic;  // cov2⁻¹
  double opacity = 0.0;
};

Projected Project(const GaussianModel& model,
                  std::size_t g,
                  const camera::AffineCamera& camera,
                  const Matrix23d& jacobian) {
  Projected p;
  const Eigen::Vector3d mean(model.means[3 * g], model.means[3 * g + 1], model.means[3 * g + 2]);
  p.uva = camera.Project(mean);
  if (!p.uva.allFinite()) return p;
  const Eigen::Vector3d log_scale(
      model.log_scales[3 * g], model.log_scales[3 * g + 1], model.log_scales[3 * g + 2]);
  const Eigen::Vector4d quat(
      model.quats[4 * g], model.quats[4 * g + 1], model.quats[4 * g + 2], model.quats[4 * g + 3]);
  if (!(quat.squaredNorm() > 0.0)) return p;
  p.cov2 = jacobian * CovarianceFromScaleQuat(log_scale, quat) * jacobian.transpose();
  p.cov2.diagonal().array() += kDilationPx2;
  const double det = p.cov2(0, 0) * p.cov2(1, 1) - p.cov2(0, 1) * p.cov2(1, 0);
  if (!(det > 0.0) || !std::isfinite(det)) return p;
  p.conic << p.cov2(1, 1) / det, -p.cov2(0, 1) / det, -p.cov2(0, 1) / det, p.cov2(0, 0) / det;
  p.mean_px = Eigen::Vector2d(camera::PixelFromNormalized(p.uva[0], camera.width),
                              camera::PixelFromNormalized(p.uva[1], camera.height));
  p.opacity = Sigmoid(model.opacity_logits[g]);
  p.valid = true;
  return p;
}

// Float key whose unsigned order is decreasing altitude.
std::uint32_t DescendingKey(float altitude) {
  std::uint32_t bits = std::bit_cast<std::uint32_t>(altitude);
  bits ^= (bits & 0x80000000u) ? 0xFFFFFFFFu : 0x80000000u;  // ascending order
  return ~bits;
}

// Stable LSD radix sort of (key << 32 | index) by the high 32 bits, 3 passes of 11 bits.
void RadixSortByHighWord(std::vector<std::uint64_t>* keys, std::vector<std::uint64_t>* scratch) {
  scratch->resize(keys->size());
  constexpr int kBits = 11, kBuckets = 1 << kBits;
  for (int pass = 0; pass < 3; ++pass) {
    const int shift = 32 + pass * kBits;
    std::array<std::uint32_t, kBuckets> count{};
    for (std::uint64_t k : *keys) ++count[(k >> shift) & (kBuckets - 1)];
    std::uint32_t sum = 0;
    for (auto& c : count) {
      const std::uint32_t n = c;
      c = sum;
      sum += n;
    }
    for (std::uint64_t k : *keys) (*scratch)[count[(k >> shift) & (kBuckets - 1)]++] = k;
    keys->swap(*scratch);
  }
}

// ---------------------------------------------------------------------------------------------
// Tile kernels. Every kernel walks a tile's list front to back (forward) or back to front
// (backward, from the per-pixel composited prefix, recovering T_k = T_{k+1}/(1−α_k)).

struct TileJob {
  const RenderState::Impl* state;
  const float* background;                  // [NC] features then altitude
  float* out_channels[kMaxFeatureDim + 1];  // planes of features then altitude
  float* out_opacity;
  std::int64_t* contributions;
};

struct BackwardJob {
  const RenderState::Impl* state;
  const float* background;                       // [NC]
  const float* dL_dchannel[kMaxFeatureDim + 1];  // planes (null = zero)
  const float* dL_dopacity;                      // plane (null = zero)
  float* pair_grads;
  int slot_size;
};

// Pair evaluation shared by the scalar forward and backward, so both take the same decisions.
inline bool ScalarAlpha(const Splat2D& s, float dx, float dy, float* gauss, float* alpha) {
  const float q = s.conic_a * dx * dx + 2.0f * s.conic_b * dx * dy + s.conic_c * dy * dy;
  if (!(q <= s.q_cut)) return false;
  *gauss = std::exp(-0.5f * q);
  *alpha = std::min(static_cast<float>(kMaxAlpha), s.opacity * *gauss);
  return *alpha >= static_cast<float>(kMinAlpha);
}

template <int NC>
void ForwardTileScalar(const TileJob& job, int tile) {
  const RenderState::Impl& st = *job.state;
  const int ts = st.tile_size;
  const int x0 = (tile % st.tiles_x) * ts, y0 = (tile / st.tiles_x) * ts;
  const std::uint32_t begin = st.tile_begin[tile], end = st.tile_begin[tile + 1];
  float* final_t =
      const_cast<float*>(st.final_transmittance.data()) + static_cast<std::size_t>(tile) * ts * ts;
  std::uint32_t* composited = const_cast<std::uint32_t*>(st.num_composited.data()) +
                              static_cast<std::size_t>(tile) * ts * ts;
  std::int64_t count = 0;
  for (int ly = 0; ly < ts; ++ly) {
    for (int lx = 0; lx < ts; ++lx) {
      const int x = x0 + lx, y = y0 + ly, local = ly * ts + lx;
      if (x >= st.width || y >= st.height) {
        final_t[local] = 1.0f;
        composited[local] = 0;
        continue;
      }
      float t = 1.0f;
      float acc[NC] = {};
      std::uint32_t last = 0;
      for (std::uint32_t e = begin; e < end; ++e) {
        const Splat2D& s = st.splats[st.entries[e].gaussian];
        float gauss, alpha;
        if (!ScalarAlpha(s,
                         static_cast<float>(x) - s.mean_x,
                         static_cast<float>(y) - s.mean_y,
                         &gauss,
                         &alpha)) {
          continue;
        }
        const float next_t = t * (1.0f - alpha);
        if (next_t < static_cast<float>(kMinTransmittance)) break;
        for (int c = 0; c < NC; ++c) acc[c] += s.channel[c] * alpha * t;
        t = next_t;
        last = e - begin + 1;
        ++count;
      }
      const std::size_t pix = static_cast<std::size_t>(y) * st.width + x;
      for (int c = 0; c < NC; ++c) job.out_channels[c][pix] = acc[c] + t * job.background[c];
      job.out_opacity[pix] = 1.0f - t;
      final_t[local] = t;
      composited[local] = last;
    }
  }
  job.contributions[tile] = count;
}

template <int NC>
void BackwardTileScalar(const BackwardJob& job, int tile) {
  const RenderState::Impl& st = *job.state;
  const int ts = st.tile_size;
  const int x0 = (tile % st.tiles_x) * ts, y0 = (tile / st.tiles_x) * ts;
  const std::uint32_t begin = st.tile_begin[tile], end = st.tile_begin[tile + 1];
  for (std::uint32_t e = begin; e < end; ++e) {
    std::fill_n(job.pair_grads + static_cast<std::size_t>(st.entries[e].pair) * job.slot_size,
                job.slot_size,
                0.0f);
  }
  const float* final_t = st.final_transmittance.data() + static_cast<std::size_t>(tile) * ts * ts;
  const std::uint32_t* composited =
      st.num_composited.data() + static_cast<std::size_t>(tile) * ts * ts;
  for (int ly = 0; ly < ts; ++ly) {
    for (int lx = 0; lx < ts; ++lx) {
      const int x = x0 + lx, y = y0 + ly, local = ly * ts + lx;
      if (x >= st.width || y >= st.height) continue;
      const std::size_t pix = static_cast<std::size_t>(y) * st.width + x;
      float dL_dc[NC];
      for (int c = 0; c < NC; ++c) dL_dc[c] = job.dL_dchannel[c] ? job.dL_dchannel[c][pix] : 0.0f;
      const float dL_do = job.dL_dopacity ? job.dL_dopacity[pix] : 0.0f;
      const float t_final = final_t[local];
      float t = t_final;
      float suffix[NC];  // Σ_{j>k} f_j α_j T_j + T_final·bg
      for (int c = 0; c < NC; ++c) suffix[c] = t_final * job.background[c];
      for (std::uint32_t e = begin + composited[local]; e-- > begin;) {
        const Splat2D& s = st.splats[st.entries[e].gaussian];
        const float dx = static_cast<float>(x) - s.mean_x, dy = static_cast<float>(y) - s.mean_y;
        float gauss, alpha;
        if (!ScalarAlpha(s, dx, dy, &gauss, &alpha)) continue;
        const float one_minus = 1.0f - alpha;
        const float t_k = t / one_minus;
        const float weight = alpha * t_k;
        float* slot = job.pair_grads + static_cast<std::size_t>(st.entries[e].pair) * job.slot_size;
        // dC_c/dα_k = f_c·T_k − suffix_c/(1−α_k); d(1−T)/dα_k = T_final/(1−α_k).
        float dL_dalpha = dL_do * t_final / one_minus;
        for (int c = 0; c < NC; ++c) {
          dL_dalpha += dL_dc[c] * (s.channel[c] * t_k - suffix[c] / one_minus);
          slot[kSlotChannels + c] += weight * dL_dc[c];
          suffix[c] += s.channel[c] * weight;
        }
        t = t_k;
        if (s.opacity * gauss >= static_cast<float>(kMaxAlpha)) continue;  // clamped: no gradient
        slot[kSlotOpacity] += dL_dalpha * gauss;
        const float dL_dq = -0.5f * alpha * dL_dalpha;
        slot[kSlotMeanX] -= dL_dq * 2.0f * (s.conic_a * dx + s.conic_b * dy);
        slot[kSlotMeanX + 1] -= dL_dq * 2.0f * (s.conic_b * dx + s.conic_c * dy);
        slot[kSlotConicA] += dL_dq * dx * dx;
        slot[kSlotConicA + 1] += dL_dq * 2.0f * dx * dy;
        slot[kSlotConicA + 2] += dL_dq * dy * dy;
      }
    }
  }
}

#ifdef EOGS_SPLAT_AVX2

// Entries are visited in list order but their Gaussians (and gradient slots) are scattered:
// fetch them this many entries ahead to hide the memory latency.
constexpr std::uint32_t kPrefetchDistance = 8;

inline void Prefetch(const void* address) {
  _mm_prefetch(static_cast<const char*>(address), _MM_HINT_T0);
}

inline void PrefetchForward(const RenderState::Impl& st, std::uint32_t e, std::uint32_t end) {
  if (e + kPrefetchDistance < end) Prefetch(&st.splats[st.entries[e + kPrefetchDistance].gaussian]);
}

// A tile's list (about a hundred entries) fits in L1: fetch all its Gaussians and slots first.
inline void PrefetchBackward(const BackwardJob& job, std::uint32_t begin, std::uint32_t end) {
  const RenderState::Impl& st = *job.state;
  for (std::uint32_t e = begin; e < end; ++e) {
    Prefetch(&st.splats[st.entries[e].gaussian]);
    Prefetch(job.pair_grads + static_cast<std::size_t>(st.entries[e].pair) * job.slot_size);
  }
}

// exp(x) for x ≤ 0 (Cephes expf scheme: x = n·ln2 + r, |r| ≤ ln2/2, degree-6 polynomial for e^r;
// relative error about 2e-7).
inline __m256 ExpAvx2(__m256 x) {
  x = _mm256_max_ps(x, _mm256_set1_ps(-87.0f));
  const __m256 n = _mm256_round_ps(_mm256_mul_ps(x, _mm256_set1_ps(1.44269504088896341f)),
                                   _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m256 r = _mm256_fnmadd_ps(n, _mm256_set1_ps(0.693359375f), x);
  r = _mm256_fnmadd_ps(n, _mm256_set1_ps(-2.12194440e-4f), r);
  __m256 p = _mm256_set1_ps(1.9875691500e-4f);
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.3981999507e-3f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(8.3334519073e-3f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(4.1665795894e-2f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.6666665459e-1f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(5.0000001201e-1f));
  const __m256 y = _mm256_add_ps(_mm256_fmadd_ps(p, _mm256_mul_ps(r, r), r), _mm256_set1_ps(1.0f));
  const __m256i e =
      _mm256_slli_epi32(_mm256_add_epi32(_mm256_cvtps_epi32(n), _mm256_set1_epi32(127)), 23);
  return _mm256_mul_ps(y, _mm256_castsi256_ps(e));
}

inline float HorizontalSum(__m256 v) {
  const __m128 lo = _mm256_castps256_ps128(v), hi = _mm256_extractf128_ps(v, 1);
  __m128 s = _mm_add_ps(lo, hi);
  s = _mm_add_ps(s, _mm_movehl_ps(s, s));
  s = _mm_add_ss(s, _mm_movehdup_ps(s));
  return _mm_cvtss_f32(s);
}

// One tile row (8 pixels) against one Gaussian: the same instructions in forward and backward,
// so both take the same contribution decisions.
struct RowEval {
  __m256 dx, dy, q, gauss, alpha, mask;
};

inline RowEval EvalRow(const Splat2D& s, __m256 dx, float dy_scalar, __m256 active) {
  RowEval r;
  r.dx = dx;
  r.dy = _mm256_set1_ps(dy_scalar);
  const __m256 ca = _mm256_set1_ps(s.conic_a);
  const __m256 two_b_dy = _mm256_set1_ps(2.0f * s.conic_b * dy_scalar);
  const __m256 c_dy2 = _mm256_set1_ps(s.conic_c * dy_scalar * dy_scalar);
  r.q = _mm256_fmadd_ps(dx, _mm256_fmadd_ps(ca, dx, two_b_dy), c_dy2);
  r.mask = _mm256_and_ps(active, _mm256_cmp_ps(r.q, _mm256_set1_ps(s.q_cut), _CMP_LE_OQ));
  return r;
}

inline void FinishAlpha(const Splat2D& s, RowEval* r) {
  r->gauss = ExpAvx2(_mm256_mul_ps(_mm256_set1_ps(-0.5f), r->q));
  r->alpha = _mm256_min_ps(_mm256_set1_ps(static_cast<float>(kMaxAlpha)),
                           _mm256_mul_ps(_mm256_set1_ps(s.opacity), r->gauss));
  r->mask = _mm256_and_ps(
      r->mask, _mm256_cmp_ps(r->alpha, _mm256_set1_ps(static_cast<float>(kMinAlpha)), _CMP_GE_OQ));
}

template <int NC>
void ForwardTileAvx2(const TileJob& job, int tile) {
  const RenderState::Impl& st = *job.state;
  constexpr int kTs = 8;
  const int x0 = (tile % st.tiles_x) * kTs, y0 = (tile / st.tiles_x) * kTs;
  const std::uint32_t begin = st.tile_begin[tile], end = st.tile_begin[tile + 1];
  const __m256 xs =
      _mm256_add_ps(_mm256_set1_ps(static_cast<float>(x0)), _mm256_setr_ps(0, 1, 2, 3, 4, 5, 6, 7));
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256 in_width =
      _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(st.width - x0), lane));
  __m256 t[kTs], acc[NC][kTs], active[kTs];
  __m256i last[kTs];
  int rows_alive = 0;
  for (int r = 0; r < kTs; ++r) {
    t[r] = _mm256_set1_ps(1.0f);
    for (int c = 0; c < NC; ++c) acc[c][r] = _mm256_setzero_ps();
    last[r] = _mm256_setzero_si256();
    active[r] = (y0 + r < st.height) ? in_width : _mm256_setzero_ps();
    rows_alive += _mm256_movemask_ps(active[r]) != 0;
  }
  std::int64_t count = 0;
  const __m256 min_t = _mm256_set1_ps(static_cast<float>(kMinTransmittance));
  const __m256 one = _mm256_set1_ps(1.0f);
  for (std::uint32_t e = begin; e < end && rows_alive > 0; ++e) {
    PrefetchForward(st, e, end);
    const Splat2D& s = st.splats[st.entries[e].gaussian];
    const int r0 = std::max(s.y_min - y0, 0), r1 = std::min(s.y_max - y0, kTs - 1);
    const __m256 dx = _mm256_sub_ps(xs, _mm256_set1_ps(s.mean_x));
    const __m256i index = _mm256_set1_epi32(static_cast<int>(e - begin + 1));
    for (int r = r0; r <= r1; ++r) {
      RowEval ev = EvalRow(s, dx, static_cast<float>(y0 + r) - s.mean_y, active[r]);
      if (_mm256_movemask_ps(ev.mask) == 0) continue;
      FinishAlpha(s, &ev);
      const __m256 next_t = _mm256_mul_ps(t[r], _mm256_sub_ps(one, ev.alpha));
      const __m256 stop = _mm256_and_ps(ev.mask, _mm256_cmp_ps(next_t, min_t, _CMP_LT_OQ));
      const __m256 take = _mm256_andnot_ps(stop, ev.mask);
      const int take_bits = _mm256_movemask_ps(take);
      if (take_bits != 0) {
        const __m256 weight = _mm256_and_ps(take, _mm256_mul_ps(ev.alpha, t[r]));
        for (int c = 0; c < NC; ++c) {
          acc[c][r] = _mm256_fmadd_ps(_mm256_set1_ps(s.channel[c]), weight, acc[c][r]);
        }
        t[r] = _mm256_blendv_ps(t[r], next_t, take);
        last[r] = _mm256_castps_si256(
            _mm256_blendv_ps(_mm256_castsi256_ps(last[r]), _mm256_castsi256_ps(index), take));
        count += std::popcount(static_cast<unsigned>(take_bits));
      }
      if (_mm256_movemask_ps(stop) != 0) {
        active[r] = _mm256_andnot_ps(stop, active[r]);
        if (_mm256_movemask_ps(active[r]) == 0) --rows_alive;
      }
    }
  }
  float* final_t = const_cast<float*>(st.final_transmittance.data()) +
                   static_cast<std::size_t>(tile) * kTs * kTs;
  std::uint32_t* composited = const_cast<std::uint32_t*>(st.num_composited.data()) +
                              static_cast<std::size_t>(tile) * kTs * kTs;
  const int nx = std::min(kTs, st.width - x0);
  for (int r = 0; r < kTs; ++r) {
    _mm256_storeu_ps(final_t + r * kTs, t[r]);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(composited + r * kTs), last[r]);
    const int y = y0 + r;
    if (y >= st.height) continue;
    alignas(32) float row[8];
    const std::size_t pix = static_cast<std::size_t>(y) * st.width + x0;
    for (int c = 0; c < NC; ++c) {
      _mm256_store_ps(row, _mm256_fmadd_ps(t[r], _mm256_set1_ps(job.background[c]), acc[c][r]));
      std::memcpy(job.out_channels[c] + pix, row, sizeof(float) * nx);
    }
    _mm256_store_ps(row, _mm256_sub_ps(one, t[r]));
    std::memcpy(job.out_opacity + pix, row, sizeof(float) * nx);
  }
  job.contributions[tile] = count;
}

template <int NC>
void BackwardTileAvx2(const BackwardJob& job, int tile) {
  const RenderState::Impl& st = *job.state;
  constexpr int kTs = 8;
  const int x0 = (tile % st.tiles_x) * kTs, y0 = (tile / st.tiles_x) * kTs;
  const std::uint32_t begin = st.tile_begin[tile], end = st.tile_begin[tile + 1];
  const float* final_t_tile =
      st.final_transmittance.data() + static_cast<std::size_t>(tile) * kTs * kTs;
  const std::uint32_t* composited_tile =
      st.num_composited.data() + static_cast<std::size_t>(tile) * kTs * kTs;
  const __m256 xs =
      _mm256_add_ps(_mm256_set1_ps(static_cast<float>(x0)), _mm256_setr_ps(0, 1, 2, 3, 4, 5, 6, 7));
  const int nx = std::min(kTs, st.width - x0);
  __m256 t[kTs], suffix[NC][kTs], dL_dc[NC][kTs];
  __m256 minus_dL_do_t[kTs];  // −dL/dO·T_final
  __m256i composited[kTs];
  std::uint32_t max_composited = 0;
  for (int r = 0; r < kTs; ++r) {
    t[r] = _mm256_loadu_ps(final_t_tile + r * kTs);
    composited[r] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(composited_tile + r * kTs));
    for (int i = 0; i < kTs; ++i) {
      max_composited = std::max(max_composited, composited_tile[r * kTs + i]);
    }
    const int y = y0 + r;
    alignas(32) float row[8] = {};
    const std::size_t pix = static_cast<std::size_t>(y) * st.width + x0;
    for (int c = 0; c < NC; ++c) {
      suffix[c][r] = _mm256_mul_ps(t[r], _mm256_set1_ps(job.background[c]));
      std::fill_n(row, 8, 0.0f);
      if (y < st.height && job.dL_dchannel[c]) std::memcpy(row, job.dL_dchannel[c] + pix, 4 * nx);
      dL_dc[c][r] = _mm256_load_ps(row);
    }
    std::fill_n(row, 8, 0.0f);
    if (y < st.height && job.dL_dopacity) std::memcpy(row, job.dL_dopacity + pix, 4 * nx);
    minus_dL_do_t[r] = _mm256_mul_ps(_mm256_load_ps(row), _mm256_sub_ps(_mm256_setzero_ps(), t[r]));
  }
  const int slot_size = job.slot_size;
  for (std::uint32_t e = begin + max_composited; e < end; ++e) {
    std::fill_n(
        job.pair_grads + static_cast<std::size_t>(st.entries[e].pair) * slot_size, slot_size, 0.0f);
  }
  const __m256 one = _mm256_set1_ps(1.0f);
  const __m256 max_alpha = _mm256_set1_ps(static_cast<float>(kMaxAlpha));
  PrefetchBackward(job, begin, begin + max_composited);
  for (std::uint32_t e = begin + max_composited; e-- > begin;) {
    const Splat2D& s = st.splats[st.entries[e].gaussian];
    const int r0 = std::max(s.y_min - y0, 0), r1 = std::min(s.y_max - y0, kTs - 1);
    const __m256 dx = _mm256_sub_ps(xs, _mm256_set1_ps(s.mean_x));
    const __m256i index = _mm256_set1_epi32(static_cast<int>(e - begin));
    __m256 g_mx = _mm256_setzero_ps(), g_my = g_mx, g_a = g_mx, g_b = g_mx, g_c = g_mx, g_o = g_mx,
           g_ch[NC];
    for (int c = 0; c < NC; ++c) g_ch[c] = _mm256_setzero_ps();
    const __m256 opacity = _mm256_set1_ps(s.opacity);
    for (int r = r0; r <= r1; ++r) {
      // Only pixels whose composited prefix includes this entry.
      const __m256 in_prefix = _mm256_castsi256_ps(_mm256_cmpgt_epi32(composited[r], index));
      RowEval ev = EvalRow(s, dx, static_cast<float>(y0 + r) - s.mean_y, in_prefix);
      if (_mm256_movemask_ps(ev.mask) == 0) continue;
      FinishAlpha(s, &ev);
      if (_mm256_movemask_ps(ev.mask) == 0) continue;
      const __m256 one_minus = _mm256_sub_ps(one, ev.alpha);
      const __m256 inv_one_minus = _mm256_div_ps(one, one_minus);
      const __m256 t_k = _mm256_mul_ps(t[r], inv_one_minus);
      const __m256 weight = _mm256_and_ps(ev.mask, _mm256_mul_ps(ev.alpha, t_k));
      __m256 dot_f = _mm256_setzero_ps(), dot_s = minus_dL_do_t[r];
      for (int c = 0; c < NC; ++c) {
        const __m256 f = _mm256_set1_ps(s.channel[c]);
        dot_f = _mm256_fmadd_ps(dL_dc[c][r], f, dot_f);
        dot_s = _mm256_fmadd_ps(dL_dc[c][r], suffix[c][r], dot_s);
        g_ch[c] = _mm256_fmadd_ps(weight, dL_dc[c][r], g_ch[c]);
        suffix[c][r] = _mm256_fmadd_ps(f, weight, suffix[c][r]);
      }
      // dL/dα_k = T_k·Σ_c dL/dC_c·f_c − (Σ_c dL/dC_c·suffix_c − dL/dO·T_final)/(1−α_k).
      const __m256 dL_dalpha = _mm256_fnmadd_ps(dot_s, inv_one_minus, _mm256_mul_ps(t_k, dot_f));
      t[r] = _mm256_blendv_ps(t[r], t_k, ev.mask);
      const __m256 grad_mask = _mm256_and_ps(
          ev.mask, _mm256_cmp_ps(_mm256_mul_ps(opacity, ev.gauss), max_alpha, _CMP_LT_OQ));
      const __m256 dL_dalpha_m = _mm256_and_ps(grad_mask, dL_dalpha);
      g_o = _mm256_fmadd_ps(dL_dalpha_m, ev.gauss, g_o);
      const __m256 dL_dq =
          _mm256_mul_ps(_mm256_mul_ps(_mm256_set1_ps(-0.5f), ev.alpha), dL_dalpha_m);
      // q = a·dx² + 2b·dx·dy + c·dy², dx = x − mean_x.
      const __m256 dq_dx_half = _mm256_fmadd_ps(
          _mm256_set1_ps(s.conic_a), ev.dx, _mm256_mul_ps(_mm256_set1_ps(s.conic_b), ev.dy));
      const __m256 dq_dy_half = _mm256_fmadd_ps(
          _mm256_set1_ps(s.conic_b), ev.dx, _mm256_mul_ps(_mm256_set1_ps(s.conic_c), ev.dy));
      g_mx = _mm256_fnmadd_ps(dL_dq, dq_dx_half, g_mx);
      g_my = _mm256_fnmadd_ps(dL_dq, dq_dy_half, g_my);
      const __m256 dL_dq_dx = _mm256_mul_ps(dL_dq, ev.dx);
      g_a = _mm256_fmadd_ps(dL_dq_dx, ev.dx, g_a);
      g_b = _mm256_fmadd_ps(dL_dq_dx, ev.dy, g_b);
      g_c = _mm256_fmadd_ps(_mm256_mul_ps(dL_dq, ev.dy), ev.dy, g_c);
    }
    float* slot = job.pair_grads + static_cast<std::size_t>(st.entries[e].pair) * slot_size;
    slot[kSlotMeanX] = 2.0f * HorizontalSum(g_mx);
    slot[kSlotMeanX + 1] = 2.0f * HorizontalSum(g_my);
    slot[kSlotConicA] = HorizontalSum(g_a);
    slot[kSlotConicA + 1] = 2.0f * HorizontalSum(g_b);
    slot[kSlotConicA + 2] = HorizontalSum(g_c);
    slot[kSlotOpacity] = HorizontalSum(g_o);
    for (int c = 0; c < NC; ++c) slot[kSlotChannels + c] = HorizontalSum(g_ch[c]);
  }
}

#endif  // EOGS_SPLAT_AVX2

#ifdef EOGS_SPLAT_AVX512

// AVX-512 variants of the AVX2 kernels above: one instruction covers two tile rows (16 lanes,
// lane i = pixel (2p + i/8, i%8) of row pair p), decisions use mask registers.
inline __m512 ExpAvx512(__m512 x) {
  x = _mm512_max_ps(x, _mm512_set1_ps(-87.0f));
  const __m512 n = _mm512_roundscale_ps(_mm512_mul_ps(x, _mm512_set1_ps(1.44269504088896341f)),
                                        _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m512 r = _mm512_fnmadd_ps(n, _mm512_set1_ps(0.693359375f), x);
  r = _mm512_fnmadd_ps(n, _mm512_set1_ps(-2.12194440e-4f), r);
  __m512 p = _mm512_set1_ps(1.9875691500e-4f);
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.3981999507e-3f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(8.3334519073e-3f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(4.1665795894e-2f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.6666665459e-1f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(5.0000001201e-1f));
  const __m512 y = _mm512_add_ps(_mm512_fmadd_ps(p, _mm512_mul_ps(r, r), r), _mm512_set1_ps(1.0f));
  return _mm512_scalef_ps(y, n);
}

struct PairEval {
  __m512 dx, dy, q, gauss, alpha;
  __mmask16 mask;
};

// The same instructions in forward and backward, so both take the same decisions.
inline PairEval EvalPair(const Splat2D& s, __m512 dx, __m512 dy, __mmask16 active) {
  PairEval r;
  r.dx = dx;
  r.dy = dy;
  const __m512 two_b_dy = _mm512_mul_ps(_mm512_set1_ps(2.0f * s.conic_b), dy);
  const __m512 c_dy2 = _mm512_mul_ps(_mm512_mul_ps(_mm512_set1_ps(s.conic_c), dy), dy);
  r.q = _mm512_fmadd_ps(dx, _mm512_fmadd_ps(_mm512_set1_ps(s.conic_a), dx, two_b_dy), c_dy2);
  r.mask = _mm512_mask_cmp_ps_mask(active, r.q, _mm512_set1_ps(s.q_cut), _CMP_LE_OQ);
  return r;
}

inline void FinishAlpha512(const Splat2D& s, PairEval* r) {
  r->gauss = ExpAvx512(_mm512_mul_ps(_mm512_set1_ps(-0.5f), r->q));
  r->alpha = _mm512_min_ps(_mm512_set1_ps(static_cast<float>(kMaxAlpha)),
                           _mm512_mul_ps(_mm512_set1_ps(s.opacity), r->gauss));
  r->mask = _mm512_mask_cmp_ps_mask(
      r->mask, r->alpha, _mm512_set1_ps(static_cast<float>(kMinAlpha)), _CMP_GE_OQ);
}

constexpr int kPairs = 4;  // row pairs per 8×8 tile

inline __m512 LaneColumn() {
  return _mm512_setr_ps(0, 1, 2, 3, 4, 5, 6, 7, 0, 1, 2, 3, 4, 5, 6, 7);
}
inline __m512 LaneRow() { return _mm512_setr_ps(0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1); }

// Loads rows 2p and 2p+1 (nx valid columns each, rows below `height` only) of a plane.
inline __m512 LoadPair(const float* plane, int width, int height, int x0, int y, int nx) {
  alignas(64) float buf[16] = {};
  if (plane != nullptr) {
    for (int k = 0; k < 2; ++k) {
      if (y + k < height) {
        std::memcpy(buf + 8 * k, plane + static_cast<std::size_t>(y + k) * width + x0, 4 * nx);
      }
    }
  }
  return _mm512_load_ps(buf);
}

inline void StorePair(__m512 v, float* plane, int width, int height, int x0, int y, int nx) {
  alignas(64) float buf[16];
  _mm512_store_ps(buf, v);
  for (int k = 0; k < 2; ++k) {
    if (y + k < height) {
      std::memcpy(plane + static_cast<std::size_t>(y + k) * width + x0, buf + 8 * k, 4 * nx);
    }
  }
}

template <int NC>
void ForwardTileAvx512(const TileJob& job, int tile) {
  const RenderState::Impl& st = *job.state;
  constexpr int kTs = 8;
  const int x0 = (tile % st.tiles_x) * kTs, y0 = (tile / st.tiles_x) * kTs;
  const std::uint32_t begin = st.tile_begin[tile], end = st.tile_begin[tile + 1];
  const __m512 xs = _mm512_add_ps(_mm512_set1_ps(static_cast<float>(x0)), LaneColumn());
  const __m512 lane_row = LaneRow();
  const int nx = std::min(kTs, st.width - x0);
  const __mmask16 cols = static_cast<__mmask16>(((1u << nx) - 1) * 0x0101u);
  __m512 t[kPairs], acc[NC][kPairs];
  __m512i last[kPairs];
  __mmask16 active[kPairs];
  int pairs_alive = 0;
  for (int p = 0; p < kPairs; ++p) {
    t[p] = _mm512_set1_ps(1.0f);
    for (int c = 0; c < NC; ++c) acc[c][p] = _mm512_setzero_ps();
    last[p] = _mm512_setzero_si512();
    const int y = y0 + 2 * p;
    active[p] =
        y + 1 < st.height ? cols : (y < st.height ? static_cast<__mmask16>(cols & 0xFF) : 0);
    pairs_alive += active[p] != 0;
  }
  std::int64_t count = 0;
  const __m512 min_t = _mm512_set1_ps(static_cast<float>(kMinTransmittance));
  const __m512 one = _mm512_set1_ps(1.0f);
  for (std::uint32_t e = begin; e < end && pairs_alive > 0; ++e) {
    PrefetchForward(st, e, end);
    const Splat2D& s = st.splats[st.entries[e].gaussian];
    const int p0 = std::max(s.y_min - y0, 0) / 2, p1 = std::min(s.y_max - y0, kTs - 1) / 2;
    const __m512 dx = _mm512_sub_ps(xs, _mm512_set1_ps(s.mean_x));
    const __m512i index = _mm512_set1_epi32(static_cast<int>(e - begin + 1));
    for (int p = p0; p <= p1; ++p) {
      if (active[p] == 0) continue;
      const __m512 dy =
          _mm512_add_ps(_mm512_set1_ps(static_cast<float>(y0 + 2 * p) - s.mean_y), lane_row);
      PairEval ev = EvalPair(s, dx, dy, active[p]);
      if (ev.mask == 0) continue;
      FinishAlpha512(s, &ev);
      const __m512 next_t = _mm512_mul_ps(t[p], _mm512_sub_ps(one, ev.alpha));
      const __mmask16 stop = _mm512_mask_cmp_ps_mask(ev.mask, next_t, min_t, _CMP_LT_OQ);
      const __mmask16 take = static_cast<__mmask16>(ev.mask & ~stop);
      if (take != 0) {
        const __m512 weight = _mm512_mul_ps(ev.alpha, t[p]);
        for (int c = 0; c < NC; ++c) {
          acc[c][p] = _mm512_mask3_fmadd_ps(_mm512_set1_ps(s.channel[c]), weight, acc[c][p], take);
        }
        t[p] = _mm512_mask_blend_ps(take, t[p], next_t);
        last[p] = _mm512_mask_blend_epi32(take, last[p], index);
        count += std::popcount(static_cast<unsigned>(take));
      }
      if (stop != 0) {
        active[p] = static_cast<__mmask16>(active[p] & ~stop);
        if (active[p] == 0) --pairs_alive;
      }
    }
  }
  float* final_t = const_cast<float*>(st.final_transmittance.data()) +
                   static_cast<std::size_t>(tile) * kTs * kTs;
  std::uint32_t* composited = const_cast<std::uint32_t*>(st.num_composited.data()) +
                              static_cast<std::size_t>(tile) * kTs * kTs;
  for (int p = 0; p < kPairs; ++p) {
    _mm512_storeu_ps(final_t + 16 * p, t[p]);
    _mm512_storeu_si512(composited + 16 * p, last[p]);
    const int y = y0 + 2 * p;
    if (y >= st.height) continue;
    for (int c = 0; c < NC; ++c) {
      StorePair(_mm512_fmadd_ps(t[p], _mm512_set1_ps(job.background[c]), acc[c][p]),
                job.out_channels[c],
                st.width,
                st.height,
                x0,
                y,
                nx);
    }
    StorePair(_mm512_sub_ps(one, t[p]), job.out_opacity, st.width, st.height, x0, y, nx);
  }
  job.contributions[tile] = count;
}

template <int NC>
void BackwardTileAvx512(const BackwardJob& job, int tile) {
  const RenderState::Impl& st = *job.state;
  constexpr int kTs = 8;
  const int x0 = (tile % st.tiles_x) * kTs, y0 = (tile / st.tiles_x) * kTs;
  const std::uint32_t begin = st.tile_begin[tile], end = st.tile_begin[tile + 1];
  const float* final_t_tile =
      st.final_transmittance.data() + static_cast<std::size_t>(tile) * kTs * kTs;
  const std::uint32_t* composited_tile =
      st.num_composited.data() + static_cast<std::size_t>(tile) * kTs * kTs;
  const __m512 xs = _mm512_add_ps(_mm512_set1_ps(static_cast<float>(x0)), LaneColumn());
  const __m512 lane_row = LaneRow();
  const int nx = std::min(kTs, st.width - x0);
  __m512 t[kPairs], suffix[NC][kPairs], dL_dc[NC][kPairs];
  __m512 minus_dL_do_t[kPairs];  // −dL/dO·T_final
  __m512i composited[kPairs];
  std::uint32_t max_composited = 0;
  for (int p = 0; p < kPairs; ++p) {
    t[p] = _mm512_loadu_ps(final_t_tile + 16 * p);
    composited[p] = _mm512_loadu_si512(composited_tile + 16 * p);
    for (int i = 0; i < 16; ++i) {
      max_composited = std::max(max_composited, composited_tile[16 * p + i]);
    }
    const int y = y0 + 2 * p;
    for (int c = 0; c < NC; ++c) {
      suffix[c][p] = _mm512_mul_ps(t[p], _mm512_set1_ps(job.background[c]));
      dL_dc[c][p] = LoadPair(job.dL_dchannel[c], st.width, st.height, x0, y, nx);
    }
    minus_dL_do_t[p] = _mm512_mul_ps(LoadPair(job.dL_dopacity, st.width, st.height, x0, y, nx),
                                     _mm512_sub_ps(_mm512_setzero_ps(), t[p]));
  }
  const int slot_size = job.slot_size;
  for (std::uint32_t e = begin + max_composited; e < end; ++e) {
    std::fill_n(
        job.pair_grads + static_cast<std::size_t>(st.entries[e].pair) * slot_size, slot_size, 0.0f);
  }
  const __m512 one = _mm512_set1_ps(1.0f);
  const __m512 max_alpha = _mm512_set1_ps(static_cast<float>(kMaxAlpha));
  PrefetchBackward(job, begin, begin + max_composited);
  for (std::uint32_t e = begin + max_composited; e-- > begin;) {
    const Splat2D& s = st.splats[st.entries[e].gaussian];
    const int p0 = std::max(s.y_min - y0, 0) / 2, p1 = std::min(s.y_max - y0, kTs - 1) / 2;
    const __m512 dx = _mm512_sub_ps(xs, _mm512_set1_ps(s.mean_x));
    const __m512i index = _mm512_set1_epi32(static_cast<int>(e - begin));
    __m512 g_mx = _mm512_setzero_ps(), g_my = g_mx, g_a = g_mx, g_b = g_mx, g_c = g_mx, g_o = g_mx,
           g_ch[NC];
    for (int c = 0; c < NC; ++c) g_ch[c] = _mm512_setzero_ps();
    const __m512 opacity = _mm512_set1_ps(s.opacity);
    for (int p = p0; p <= p1; ++p) {
      // Only pixels whose composited prefix includes this entry.
      const __mmask16 in_prefix = _mm512_cmpgt_epu32_mask(composited[p], index);
      if (in_prefix == 0) continue;
      const __m512 dy =
          _mm512_add_ps(_mm512_set1_ps(static_cast<float>(y0 + 2 * p) - s.mean_y), lane_row);
      PairEval ev = EvalPair(s, dx, dy, in_prefix);
      if (ev.mask == 0) continue;
      FinishAlpha512(s, &ev);
      if (ev.mask == 0) continue;
      const __mmask16 m = ev.mask;
      const __m512 one_minus = _mm512_sub_ps(one, ev.alpha);
      const __m512 inv_one_minus = _mm512_div_ps(one, one_minus);
      const __m512 t_k = _mm512_mul_ps(t[p], inv_one_minus);
      const __m512 weight = _mm512_maskz_mul_ps(m, ev.alpha, t_k);
      __m512 dot_f = _mm512_setzero_ps(), dot_s = minus_dL_do_t[p];
      for (int c = 0; c < NC; ++c) {
        const __m512 f = _mm512_set1_ps(s.channel[c]);
        dot_f = _mm512_fmadd_ps(dL_dc[c][p], f, dot_f);
        dot_s = _mm512_fmadd_ps(dL_dc[c][p], suffix[c][p], dot_s);
        g_ch[c] = _mm512_fmadd_ps(weight, dL_dc[c][p], g_ch[c]);
        suffix[c][p] = _mm512_fmadd_ps(f, weight, suffix[c][p]);
      }
      // dL/dα_k = T_k·Σ_c dL/dC_c·f_c − (Σ_c dL/dC_c·suffix_c − dL/dO·T_final)/(1−α_k).
      const __m512 dL_dalpha = _mm512_fnmadd_ps(dot_s, inv_one_minus, _mm512_mul_ps(t_k, dot_f));
      t[p] = _mm512_mask_blend_ps(m, t[p], t_k);
      const __mmask16 grad_mask =
          _mm512_mask_cmp_ps_mask(m, _mm512_mul_ps(opacity, ev.gauss), max_alpha, _CMP_LT_OQ);
      const __m512 dL_dalpha_m = _mm512_maskz_mov_ps(grad_mask, dL_dalpha);
      g_o = _mm512_fmadd_ps(dL_dalpha_m, ev.gauss, g_o);
      const __m512 dL_dq =
          _mm512_mul_ps(_mm512_mul_ps(_mm512_set1_ps(-0.5f), ev.alpha), dL_dalpha_m);
      // q = a·dx² + 2b·dx·dy + c·dy², dx = x − mean_x.
      const __m512 dq_dx_half = _mm512_fmadd_ps(
          _mm512_set1_ps(s.conic_a), ev.dx, _mm512_mul_ps(_mm512_set1_ps(s.conic_b), ev.dy));
      const __m512 dq_dy_half = _mm512_fmadd_ps(
          _mm512_set1_ps(s.conic_b), ev.dx, _mm512_mul_ps(_mm512_set1_ps(s.conic_c), ev.dy));
      g_mx = _mm512_fnmadd_ps(dL_dq, dq_dx_half, g_mx);
      g_my = _mm512_fnmadd_ps(dL_dq, dq_dy_half, g_my);
      const __m512 dL_dq_dx = _mm512_mul_ps(dL_dq, ev.dx);
      g_a = _mm512_fmadd_ps(dL_dq_dx, ev.dx, g_a);
      g_b = _mm512_fmadd_ps(dL_dq_dx, ev.dy, g_b);
      g_c = _mm512_fmadd_ps(_mm512_mul_ps(dL_dq, ev.dy), ev.dy, g_c);
    }
    float* slot = job.pair_grads + static_cast<std::size_t>(st.entries[e].pair) * slot_size;
    slot[kSlotMeanX] = 2.0f * _mm512_reduce_add_ps(g_mx);
    slot[kSlotMeanX + 1] = 2.0f * _mm512_reduce_add_ps(g_my);
    slot[kSlotConicA] = _mm512_reduce_add_ps(g_a);
    slot[kSlotConicA + 1] = 2.0f * _mm512_reduce_add_ps(g_b);
    slot[kSlotConicA + 2] = _mm512_reduce_add_ps(g_c);
    slot[kSlotOpacity] = _mm512_reduce_add_ps(g_o);
    for (int c = 0; c < NC; ++c) slot[kSlotChannels + c] = _mm512_reduce_add_ps(g_ch[c]);
  }
}

#endif  // EOGS_SPLAT_AVX512

using ForwardFn = void (*)(const TileJob&, int);
using BackwardFn = void (*)(const BackwardJob&, int);

template <int NC>
void PickKernels(RasterKernel kernel, ForwardFn* forward, BackwardFn* backward) {
#ifdef EOGS_SPLAT_AVX512
  if (kernel == RasterKernel::kVectorized || kernel == RasterKernel::kAvx512) {
    *forward = ForwardTileAvx512<NC>;
    *backward = BackwardTileAvx512<NC>;
    return;
  }
#endif
#ifdef EOGS_SPLAT_AVX2
  if (kernel == RasterKernel::kVectorized || kernel == RasterKernel::kAvx2) {
    *forward = ForwardTileAvx2<NC>;
    *backward = BackwardTileAvx2<NC>;
    return;
  }
#endif
  EOGS_CHECK(kernel == RasterKernel::kScalar || kernel == RasterKernel::kVectorized);
  *forward = ForwardTileScalar<NC>;
  *backward = BackwardTileScalar<NC>;
}

void Kernels(RasterKernel kernel, int num_channels, ForwardFn* forward, BackwardFn* backward) {
  switch (num_channels) {
    case 1:
      return PickKernels<1>(kernel, forward, backward);
    case 2:
      return PickKernels<2>(kernel, forward, backward);
    case 3:
      return PickKernels<3>(kernel, forward, backward);
    case 4:
      return PickKernels<4>(kernel, forward, backward);
    case 5:
      return PickKernels<5>(kernel, forward, backward);
    case 6:
      return PickKernels<6>(kernel, forward, backward);
    case 7:
      return PickKernels<7>(kernel, forward, backward);
    default:
      EOGS_CHECK(false) << "num_channels=" << num_channels;
  }
}

constexpr std::size_t kGaussianGrain = 4096;
constexpr std::size_t kTileGrain = 4;
constexpr std::size_t kBinGrain = 32768;  // ordered Gaussians per binning chunk

}  // namespace

RenderOutput RasterizeForward(const GaussianModel& model,
                              const camera::AffineCamera& camera,
                              const RenderSettings& settings,
                              RenderState* state) {
  RenderOutput out;
  RasterizeForward(model, camera, settings, state, &out);
  return out;
}

void RasterizeForward(const GaussianModel& model,
                      const camera::AffineCamera& camera,
                      const RenderSettings& settings,
                      RenderState* state,
                      RenderOutput* output) {
  EOGS_CHECK(state != nullptr && output != nullptr);
  model.CheckShapes();
  settings.Check(model.feature_dim);
  EOGS_CHECK(camera.width > 0 && camera.height > 0)
      << "camera raster " << camera.width << "x" << camera.height;
  RenderState::Impl& st = state->impl();
  const std::size_t n = model.size();
  // Channels composited: the rendered features, then the altitude.
  const int d = settings.altitude_only ? 0 : model.feature_dim, num_channels = d + 1;
  st.width = camera.width;
  st.height = camera.height;
  st.feature_dim = model.feature_dim;
  st.rendered_features = d;
  st.kernel = settings.kernel;
  st.tile_size = settings.tile_size;
  const int ts = st.tile_size;
  st.tiles_x = (st.width + ts - 1) / ts;
  st.tiles_y = (st.height + ts - 1) / ts;
  const int num_tiles = st.tiles_x * st.tiles_y;

  // 1. Project every Gaussian, bound its support, count its tiles.
  st.splats.resize(n);
  st.tile_box.resize(4 * n);
  st.conic_opacity.resize(4 * n);
  std::vector<float>& altitude = st.altitude;
  altitude.resize(n);
  const Matrix23d jacobian = ScreenJacobian(camera);
  util::ParallelFor(n, kGaussianGrain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t g = begin; g < end; ++g) {
      std::int32_t* box = &st.tile_box[4 * g];
      box[0] = 0, box[1] = 0, box[2] = -1, box[3] = -1;
      const Projected p = Project(model, g, camera, jacobian);
      if (!p.valid) continue;
      double* co = &st.conic_opacity[4 * g];
      co[0] = p.conic(0, 0), co[1] = p.conic(0, 1), co[2] = p.conic(1, 1), co[3] = p.opacity;
      // α ≥ 1/255 needs o·G ≥ 1/255, i.e. q ≤ 2·ln(255·o); the support is also cut at 3σ.
      const double q_cut =
          std::min(kMaxMahalanobisSq, 2.0 * std::log(std::max(p.opacity, 1e-30) / kMinAlpha));
      double half_x, half_y;
      if (settings.tight_bounds) {
        if (q_cut <= 0.0) continue;
        half_x = std::sqrt(q_cut * p.cov2(0, 0));
        half_y = std::sqrt(q_cut * p.cov2(1, 1));
      } else {
        const double mid = 0.5 * p.cov2.trace();
        const double lambda_max =
            mid +
            std::sqrt(std::max(
                0.1, mid * mid - (p.cov2(0, 0) * p.cov2(1, 1) - p.cov2(0, 1) * p.cov2(1, 0))));
        half_x = half_y = std::ceil(3.0 * std::sqrt(lambda_max));
      }
      const double x_lo = std::max(std::ceil(p.mean_px[0] - half_x), 0.0);
      const double x_hi = std::min(std::floor(p.mean_px[0] + half_x), st.width - 1.0);
      const double y_lo = std::max(std::ceil(p.mean_px[1] - half_y), 0.0);
      const double y_hi = std::min(std::floor(p.mean_px[1] + half_y), st.height - 1.0);
      if (!(x_lo <= x_hi && y_lo <= y_hi)) continue;
      Splat2D& s = st.splats[g];
      s.mean_x = static_cast<float>(p.mean_px[0]);
      s.mean_y = static_cast<float>(p.mean_px[1]);
      s.conic_a = static_cast<float>(p.conic(0, 0));
      s.conic_b = static_cast<float>(p.conic(0, 1));
      s.conic_c = static_cast<float>(p.conic(1, 1));
      s.opacity = static_cast<float>(p.opacity);
      s.q_cut = static_cast<float>(q_cut);
      s.y_min = static_cast<std::int32_t>(y_lo);
      s.y_max = static_cast<std::int32_t>(y_hi);
      for (int c = 0; c < d; ++c) {
        s.channel[c] =
            static_cast<float>(FeatureToColour(model.features[g * model.feature_dim + c]));
      }
      s.channel[d] = static_cast<float>(p.uva[2]);
      altitude[g] = s.channel[d];
      box[0] = static_cast<std::int32_t>(x_lo) / ts;
      box[1] = static_cast<std::int32_t>(y_lo) / ts;
      box[2] = static_cast<std::int32_t>(x_hi) / ts;
      box[3] = static_cast<std::int32_t>(y_hi) / ts;
    }
  });

  // 2. Order visible Gaussians by decreasing altitude (stable: ties keep index order), and give
  // each its gradient slots in index order.
  st.pair_offset.assign(n + 1, 0);
  st.sort_keys.clear();
  for (std::size_t g = 0; g < n; ++g) {
    const std::int32_t* box = &st.tile_box[4 * g];
    std::uint64_t tiles = 0;
    if (box[2] >= box[0]) {
      tiles = static_cast<std::uint64_t>(box[2] - box[0] + 1) * (box[3] - box[1] + 1);
      st.sort_keys.push_back(static_cast<std::uint64_t>(DescendingKey(altitude[g])) << 32 | g);
    }
    const std::uint64_t next = st.pair_offset[g] + tiles;
    if (next > std::numeric_limits<std::uint32_t>::max()) {
      throw NumericError("splat: more than 2^32 Gaussian-tile pairs; render a smaller view");
    }
    st.pair_offset[g + 1] = static_cast<std::uint32_t>(next);
  }
  RadixSortByHighWord(&st.sort_keys, &st.sort_scratch);
  const std::size_t num_visible = st.sort_keys.size();
  st.order.resize(num_visible);
  for (std::size_t i = 0; i < num_visible; ++i) {
    st.order[i] = static_cast<std::uint32_t>(st.sort_keys[i] & 0xFFFFFFFFu);
  }

  // 3. Bin: per-tile lists in front-to-back order, a counting sort by tile of the ordered pairs.
  // The ordered list is cut into chunks that count, then write, their pairs in parallel; chunk k
  // writes each tile's entries after those of chunks < k, so the lists are those of a serial
  // pass whatever the thread count.
  const std::size_t num_chunks = std::max<std::size_t>(1, util::NumChunks(num_visible, kBinGrain));
  st.bin_counts.assign(num_chunks * num_tiles, 0);
  auto for_each_tile_of = [&](std::uint32_t g, auto&& visit) {
    const std::int32_t* box = &st.tile_box[4 * g];
    for (int ty = box[1]; ty <= box[3]; ++ty) {
      for (int tx = box[0]; tx <= box[2]; ++tx) visit(ty * st.tiles_x + tx);
    }
  };
  util::ParallelForChunks(num_chunks, [&](std::size_t chunk) {
    std::uint32_t* counts = &st.bin_counts[chunk * num_tiles];
    const std::size_t end = std::min(num_visible, (chunk + 1) * kBinGrain);
    for (std::size_t i = chunk * kBinGrain; i < end; ++i) {
      for_each_tile_of(st.order[i], [&](int t) { ++counts[t]; });
    }
  });
  // bin_counts becomes each chunk's first slot per tile; tile_begin the tiles' list starts.
  st.tile_begin.assign(num_tiles + 1, 0);
  std::uint32_t running = 0;
  for (int t = 0; t < num_tiles; ++t) {
    st.tile_begin[t] = running;
    for (std::size_t chunk = 0; chunk < num_chunks; ++chunk) {
      std::uint32_t& slot = st.bin_counts[chunk * num_tiles + t];
      const std::uint32_t count = slot;
      slot = running;
      running += count;
    }
  }
  st.tile_begin[num_tiles] = running;
  const std::uint32_t num_pairs = st.pair_offset[n];
  EOGS_CHECK(running == num_pairs) << running << " binned pairs, " << num_pairs << " counted";
  st.entries.resize(num_pairs);
  util::ParallelForChunks(num_chunks, [&](std::size_t chunk) {
    std::uint32_t* cursor = &st.bin_counts[chunk * num_tiles];
    const std::size_t end = std::min(num_visible, (chunk + 1) * kBinGrain);
    for (std::size_t i = chunk * kBinGrain; i < end; ++i) {
      const std::uint32_t g = st.order[i];
      std::uint32_t pair = st.pair_offset[g];
      for_each_tile_of(g, [&](int t) { st.entries[cursor[t]++] = TileEntry{g, pair++}; });
    }
  });

  // 4. Composite every tile.
  RenderOutput& out = *output;
  // Every pixel is written below: reuse the caller's buffers when their shapes match.
  auto reshape = [&](util::ImageF* image, int channels) {
    if (image->channels() != channels || image->height() != st.height ||
        image->width() != st.width) {
      *image = util::ImageF(channels, st.height, st.width);
    }
  };
  if (d > 0) {
    reshape(&out.features, d);
  } else {
    out.features = util::ImageF();
  }
  reshape(&out.altitude_m, 1);
  reshape(&out.opacity, 1);
  out.num_contributions = 0;
  const std::size_t tile_pixels = static_cast<std::size_t>(ts) * ts;
  st.final_transmittance.resize(num_tiles * tile_pixels);
  st.num_composited.resize(num_tiles * tile_pixels);
  st.tile_contributions.assign(num_tiles, 0);
  float background[kMaxFeatureDim + 1];
  for (int c = 0; c < d; ++c) background[c] = settings.background[c];
  background[d] = settings.background_altitude_m;
  TileJob job{&st, background, {}, out.opacity.plane(0), st.tile_contributions.data()};
  for (int c = 0; c < d; ++c) job.out_channels[c] = out.features.plane(c);
  job.out_channels[d] = out.altitude_m.plane(0);
  ForwardFn forward;
  BackwardFn backward;
  Kernels(settings.kernel, num_channels, &forward, &backward);
  util::ParallelFor(num_tiles, kTileGrain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t t = begin; t < end; ++t) forward(job, static_cast<int>(t));
  });
  for (std::int64_t c : st.tile_contributions) out.num_contributions += c;
  out.num_tile_pairs = num_pairs;
}

void RasterizeBackward(const GaussianModel& model,
                       const camera::AffineCamera& camera,
                       const RenderSettings& settings,
                       const RenderState& state,
                       const RenderOutputGrads& output_grads,
                       GaussianGrads* grads,
                       CameraGrads* camera_grads,
                       ScreenGradientStats* screen_stats) {
  EOGS_CHECK(grads != nullptr);
  const RenderState::Impl& st = state.impl();
  const std::size_t n = model.size();
  const int feature_dim = model.feature_dim;
  const int d = settings.altitude_only ? 0 : feature_dim, num_channels = d + 1;
  EOGS_CHECK(st.width == camera.width && st.height == camera.height &&
             st.feature_dim == feature_dim && st.rendered_features == d && st.splats.size() == n &&
             st.kernel == settings.kernel && st.tile_size == settings.tile_size)
      << "RasterizeBackward needs the state of the matching RasterizeForward";
  EOGS_CHECK(grads->size() == n && grads->feature_dim == feature_dim &&
             grads->dL_dmeans.size() == 3 * n && grads->dL_dfeatures.size() == n * feature_dim)
      << "gradient buffers must be shaped like the model";
  EOGS_CHECK(screen_stats == nullptr ||
             (screen_stats->norm_sum.size() == n && screen_stats->count.size() == n))
      << "screen gradient statistics must be sized like the model";
  auto plane_or_null = [&](const util::ImageF& image, int channels, int c) -> const float* {
    if (image.empty()) return nullptr;
    EOGS_CHECK(image.channels() == channels && image.height() == st.height &&
               image.width() == st.width)
        << "output gradient of shape [" << image.channels() << ", " << image.height() << ", "
        << image.width() << "]";
    return image.plane(c);
  };

  // 1. Per tile, per pair: dL/d(2D mean, conic, opacity, channels) into its gradient slot.
  const int slot_size = SlotSize(num_channels);
  const std::uint32_t num_pairs = st.pair_offset[n];
  st.pair_grads.resize(static_cast<std::size_t>(num_pairs) * slot_size);
  float background[kMaxFeatureDim + 1];
  for (int c = 0; c < d; ++c) background[c] = settings.background[c];
  background[d] = settings.background_altitude_m;
  BackwardJob job{&st,
                  background,
                  {},
                  plane_or_null(output_grads.dL_dopacity, 1, 0),
                  st.pair_grads.data(),
                  slot_size};
  EOGS_CHECK(d > 0 || output_grads.dL_dfeatures.empty())
      << "an altitude_only render has no feature output to take a gradient from";
  for (int c = 0; c < d; ++c) job.dL_dchannel[c] = plane_or_null(output_grads.dL_dfeatures, d, c);
  job.dL_dchannel[d] = plane_or_null(output_grads.dL_daltitude_m, 1, 0);
  ForwardFn forward;
  BackwardFn backward;
  Kernels(settings.kernel, num_channels, &forward, &backward);
  const int num_tiles = st.tiles_x * st.tiles_y;
  util::ParallelFor(num_tiles, kTileGrain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t t = begin; t < end; ++t) backward(job, static_cast<int>(t));
  });

  // 2. Per Gaussian: sum its slots in order, then back through the projection (double).
  const Matrix23d jacobian = ScreenJacobian(camera);
  const double du_dpx = 1.0 / camera::PixelsPerNormalizedUnit(camera.width);
  const double dv_dpy = 1.0 / camera::PixelsPerNormalizedUnit(camera.height);
  std::vector<Eigen::Vector2d> chunk_db(util::NumChunks(n, kGaussianGrain),
                                        Eigen::Vector2d::Zero());
  util::ParallelForChunks(chunk_db.size(), [&](std::size_t chunk) {
    const std::size_t begin = chunk * kGaussianGrain, end = std::min(n, begin + kGaussianGrain);
    double sum[kSlotChannels + kMaxFeatureDim + 1];
    for (std::size_t g = begin; g < end; ++g) {
      const std::uint32_t first = st.pair_offset[g], last = st.pair_offset[g + 1];
      if (first == last) continue;
      std::fill_n(sum, slot_size, 0.0);
      for (std::uint32_t p = first; p < last; ++p) {
        const float* slot = st.pair_grads.data() + static_cast<std::size_t>(p) * slot_size;
        for (int k = 0; k < slot_size; ++k) sum[k] += slot[k];
      }
      const double* co = &st.conic_opacity[4 * g];
      Eigen::Matrix2d conic;
      conic << co[0], co[1], co[1], co[2];
      const double opacity = co[3];
      // Chain: pixels -> (u, v); conic -> Σ₂ (dK⁻¹ = −K⁻¹ dK K⁻¹) -> Σ = Jᵀ(·)J -> scale, quat.
      const double dL_du = sum[kSlotMeanX] / du_dpx, dL_dv = sum[kSlotMeanX + 1] / dv_dpy;
      Eigen::Matrix2d dL_dconic;
      dL_dconic << sum[kSlotConicA], 0.5 * sum[kSlotConicA + 1], 0.5 * sum[kSlotConicA + 1],
          sum[kSlotConicA + 2];
      const Eigen::Matrix2d dL_dcov2 = -conic * dL_dconic * conic;
      const Eigen::Matrix3d dL_dcov = jacobian.transpose() * dL_dcov2 * jacobian;
      const Eigen::Vector3d log_scale(
          model.log_scales[3 * g], model.log_scales[3 * g + 1], model.log_scales[3 * g + 2]);
      const Eigen::Vector4d quat(model.quats[4 * g],
                                 model.quats[4 * g + 1],
                                 model.quats[4 * g + 2],
                                 model.quats[4 * g + 3]);
      Eigen::Vector3d dL_dlog_scale;
      Eigen::Vector4d dL_dquat;
      CovarianceFromScaleQuatBackward(log_scale, quat, dL_dcov, &dL_dlog_scale, &dL_dquat);
      const double dL_daltitude = sum[kSlotChannels + d];
      const Eigen::Vector3d dL_dmean = camera.A.row(0).transpose() * dL_du +
                                       camera.A.row(1).transpose() * dL_dv +
                                       camera.A.row(2).transpose() * dL_daltitude;
      for (int k = 0; k < 3; ++k) {
        grads->dL_dmeans[3 * g + k] += static_cast<float>(dL_dmean[k]);
        grads->dL_dlog_scales[3 * g + k] += static_cast<float>(dL_dlog_scale[k]);
      }
      for (int k = 0; k < 4; ++k) grads->dL_dquats[4 * g + k] += static_cast<float>(dL_dquat[k]);
      grads->dL_dopacity_logits[g] +=
          static_cast<float>(sum[kSlotOpacity] * opacity * (1.0 - opacity));
      for (int c = 0; c < d; ++c) {
        grads->dL_dfeatures[g * feature_dim + c] +=
            static_cast<float>(sum[kSlotChannels + c] * kColourPerFeature);
      }
      chunk_db[chunk] += Eigen::Vector2d(dL_du, dL_dv);
      if (screen_stats != nullptr) {
        screen_stats->norm_sum[g] += std::hypot(dL_du, dL_dv);
        ++screen_stats->count[g];
      }
    }
  });
  if (camera_grads != nullptr) {
    for (const Eigen::Vector2d& db : chunk_db) camera_grads->dL_db_uv += db;
  }
}

}  // namespace eogs::splat
