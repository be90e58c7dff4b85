// `eogs bench raster`: forward+backward timing of the splat rasterizer on a JAX_068-size view
// (800×800) with satellite-like Gaussian scenes (METHOD §2.2 initial state and a converged-like
// surface), against the straightforward scalar tile baseline, plus the machine's FMA peak.
#include <sys/resource.h>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#endif

#include "command.h"
#include "commands.h"

#include "splat/gaussian_model.h"
#include "splat/rasterizer.h"
#include "util/error.h"
#include "util/parallel.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

namespace eogs::app {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

// User + system CPU time of the whole process, ms. Unlike wall time it does not grow when
// other processes compete for the cores, so it shows the work itself on a busy machine.
double ProcessCpuMs() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return (usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) * 1e3 +
         (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) * 1e-3;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// A JAX_068-like affine camera: 800×800 px at 0.3 m GSD (240 m across), scene scale s = 250 m,
// slightly rotated and about 20° off nadir.
constexpr double kSceneScaleM = 250.0;
constexpr double kGsdM = 0.3;
constexpr int kRasterPx = 800;
constexpr double kHalfBoxWorld = 0.55;  // ±137 m: covers the view plus its oblique shift

camera::AffineCamera BenchCamera() {
  camera::AffineCamera cam;
  cam.width = cam.height = kRasterPx;
  const double k = kSceneScaleM / (0.5 * kRasterPx * kGsdM);  // normalised units per world unit
  const double c = std::cos(0.09), s = std::sin(0.09);
  cam.A << k * c, k * s, 0.36 * k,  //
      -k * s * 1.01, k * c * 1.01, -0.12 * k, 0.0, 0.0, kSceneScaleM;
  cam.b << 0.01, -0.02, 0.0;
  return cam;
}

float WorldFromMetres(double m) { return static_cast<float>(m / kSceneScaleM); }

// METHOD §2.2 initial state: uniform in the box at density 0.13 /m³ (box height from N),
// isotropic σ ≈ sqrt(mean squared distance to the 3 nearest neighbours) of that density,
// identity rotation, opacity 0.01, colour 1.1.
splat::GaussianModel InitialScene(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::lognormal_distribution<double> spread(0.0, 0.25);
  const double side_m = 2 * kHalfBoxWorld * kSceneScaleM, density = 0.13;
  const double height_m = n / (density * side_m * side_m);
  // E[d_k²] of a Poisson process, averaged over k = 1..3: ≈ 1.471·(4πρ/3)^(−2/3).
  const double knn_sigma_m = std::sqrt(1.471 * std::pow(4.0 * M_PI * density / 3.0, -2.0 / 3.0));
  splat::GaussianModel m;
  m.Resize(n, 3);
  for (std::size_t g = 0; g < n; ++g) {
    m.means[3 * g] = static_cast<float>((2 * unit(rng) - 1) * kHalfBoxWorld);
    m.means[3 * g + 1] = static_cast<float>((2 * unit(rng) - 1) * kHalfBoxWorld);
    m.means[3 * g + 2] = WorldFromMetres(unit(rng) * height_m);
    const float log_s = std::log(WorldFromMetres(knn_sigma_m * spread(rng)));
    for (int k = 0; k < 3; ++k) m.log_scales[3 * g + k] = log_s;
    m.opacity_logits[g] = static_cast<float>(splat::Logit(0.01));
    for (int c = 0; c < 3; ++c)
      m.features[3 * g + c] = static_cast<float>(splat::ColourToFeature(1.1));
  }
  return m;
}

// Converged-like: Gaussians on a built-up surface (ground plus 8–30 m blocks on a 40 m grid),
// flat (σ_h ≈ 0.5 m, σ_v = 0.12 m), randomly yawed and slightly tilted, opacity around 0.5.
splat::GaussianModel ConvergedScene(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::lognormal_distribution<double> spread(0.0, 0.3);
  auto surface_m = [](double x_m, double y_m) {
    const double cell = 40.0;
    const int ix = static_cast<int>(std::floor(x_m / cell)),
              iy = static_cast<int>(std::floor(y_m / cell));
    const double fx = x_m / cell - ix, fy = y_m / cell - iy;
    const unsigned hash = static_cast<unsigned>(ix * 73856093 ^ iy * 19349663);
    const bool building = (hash % 3) != 0 && fx > 0.2 && fx < 0.8 && fy > 0.2 && fy < 0.8;
    return 2.0 + 0.02 * x_m + (building ? 8.0 + (hash % 23) : 0.0);
  };
  splat::GaussianModel m;
  m.Resize(n, 3);
  for (std::size_t g = 0; g < n; ++g) {
    const double x = (2 * unit(rng) - 1) * kHalfBoxWorld, y = (2 * unit(rng) - 1) * kHalfBoxWorld;
    m.means[3 * g] = static_cast<float>(x);
    m.means[3 * g + 1] = static_cast<float>(y);
    m.means[3 * g + 2] =
        WorldFromMetres(surface_m(x * kSceneScaleM, y * kSceneScaleM) + 0.2 * normal(rng));
    m.log_scales[3 * g] = std::log(WorldFromMetres(0.5 * spread(rng)));
    m.log_scales[3 * g + 1] = std::log(WorldFromMetres(0.5 * spread(rng)));
    m.log_scales[3 * g + 2] = std::log(WorldFromMetres(0.12));
    const double yaw = 2 * M_PI * unit(rng), tilt = 0.15 * normal(rng);
    m.quats[4 * g] = static_cast<float>(std::cos(yaw / 2));
    m.quats[4 * g + 1] = static_cast<float>(tilt);
    m.quats[4 * g + 2] = static_cast<float>(0.5 * tilt);
    m.quats[4 * g + 3] = static_cast<float>(std::sin(yaw / 2));
    m.opacity_logits[g] = static_cast<float>(normal(rng));
    for (int c = 0; c < 3; ++c) m.features[3 * g + c] = static_cast<float>(normal(rng));
  }
  return m;
}

struct CaseSpec {
  std::string name;
  bool converged;
  std::size_t n;
};

const std::vector<CaseSpec>& AllCases() {
  static const std::vector<CaseSpec> cases = {{"init_100k", false, 100000},
                                              {"init_300k", false, 300000},
                                              {"init_1m", false, 1000000},
                                              {"converged_100k", true, 100000},
                                              {"converged_300k", true, 300000},
                                              {"converged_1m", true, 1000000}};
  return cases;
}

struct Timing {
  std::int64_t pairs = 0, tile_pairs = 0;
  double ms_fwd = 0.0, ms_bwd = 0.0;
  double cpu_ms_fwd = 0.0, cpu_ms_bwd = 0.0;  // summed over threads
};

Timing TimeRaster(const splat::GaussianModel& model,
                  const camera::AffineCamera& cam,
                  const splat::RenderSettings& settings,
                  int repeats) {
  splat::RenderState state;
  splat::GaussianGrads grads = splat::GaussianGrads::ZerosLike(model);
  // Loss gradient of an L1-like photometric term plus the altitude and opacity channels.
  splat::RenderOutputGrads out_grads{util::ImageF(3, cam.height, cam.width, 1e-6f),
                                     util::ImageF(1, cam.height, cam.width, 1e-8f),
                                     util::ImageF(1, cam.height, cam.width, 1e-7f)};
  std::vector<double> fwd, bwd, cpu_fwd, cpu_bwd;
  splat::RenderOutput out;
  Timing t;
  for (int r = 0; r <= repeats; ++r) {  // run 0 warms up allocations
    double cpu_start = ProcessCpuMs();
    auto start = Clock::now();
    splat::RasterizeForward(model, cam, settings, &state, &out);
    const double ms_fwd = MsSince(start), cpu_ms_fwd = ProcessCpuMs() - cpu_start;
    grads.SetZero();
    splat::CameraGrads cam_grads;
    cpu_start = ProcessCpuMs();
    start = Clock::now();
    splat::RasterizeBackward(model, cam, settings, state, out_grads, &grads, &cam_grads);
    const double ms_bwd = MsSince(start), cpu_ms_bwd = ProcessCpuMs() - cpu_start;
    t.pairs = out.num_contributions;
    t.tile_pairs = out.num_tile_pairs;
    if (r > 0 || repeats == 0) {
      fwd.push_back(ms_fwd);
      bwd.push_back(ms_bwd);
      cpu_fwd.push_back(cpu_ms_fwd);
      cpu_bwd.push_back(cpu_ms_bwd);
    }
  }
  t.ms_fwd = Median(fwd);
  t.ms_bwd = Median(bwd);
  t.cpu_ms_fwd = Median(cpu_fwd);
  t.cpu_ms_bwd = Median(cpu_bwd);
  return t;
}

// FMA throughput: each thread runs 10 independent chains of vector FMAs for a fixed count.
double FmaPeakGflops(int vector_floats) {
  const std::size_t chunks = static_cast<std::size_t>(std::max(1, util::MaxThreads()));
  const long iterations = 20'000'000;
  std::vector<float> sink(chunks * 16, 0.0f);
  const auto start = Clock::now();
  util::ParallelForChunks(chunks, [&](std::size_t c) {
#if defined(__AVX512F__)
    if (vector_floats == 16) {
      __m512 acc[10];
      for (int k = 0; k < 10; ++k) acc[k] = _mm512_set1_ps(1.0f + k * 1e-3f);
      const __m512 a = _mm512_set1_ps(0.999999f), b = _mm512_set1_ps(1e-7f);
      for (long i = 0; i < iterations; ++i) {
        for (int k = 0; k < 10; ++k) acc[k] = _mm512_fmadd_ps(acc[k], a, b);
      }
      __m512 s = acc[0];
      for (int k = 1; k < 10; ++k) s = _mm512_add_ps(s, acc[k]);
      _mm512_storeu_ps(&sink[c * 16], s);
      return;
    }
#endif
#if defined(__AVX2__) && defined(__FMA__)
    __m256 acc[10];
    for (int k = 0; k < 10; ++k) acc[k] = _mm256_set1_ps(1.0f + k * 1e-3f);
    const __m256 a = _mm256_set1_ps(0.999999f), b = _mm256_set1_ps(1e-7f);
    for (long i = 0; i < iterations; ++i) {
      for (int k = 0; k < 10; ++k) acc[k] = _mm256_fmadd_ps(acc[k], a, b);
    }
    __m256 s = acc[0];
    for (int k = 1; k < 10; ++k) s = _mm256_add_ps(s, acc[k]);
    _mm256_storeu_ps(&sink[c * 16], s);
#else
    float acc[10];
    for (int k = 0; k < 10; ++k) acc[k] = 1.0f + k * 1e-3f;
    for (long i = 0; i < iterations; ++i) {
      for (int k = 0; k < 10; ++k) acc[k] = std::fma(acc[k], 0.999999f, 1e-7f);
    }
    for (int k = 0; k < 10; ++k) sink[c * 16] += acc[k];
#endif
  });
  const double seconds = MsSince(start) * 1e-3;
#if !(defined(__AVX2__) && defined(__FMA__))
  vector_floats = 1;
#endif
  double guard = 0.0;
  for (float v : sink) guard += v;
  if (!std::isfinite(guard)) return 0.0;
  return 2.0 * 10.0 * vector_floats * iterations * chunks / seconds * 1e-9;
}

class BenchCommand : public Command {
 public:
  const char* Name() const override { return "bench"; }
  const char* Description() const override {
    return "Benchmark the compute kernels (raster: Gaussian rasterizer forward+backward)";
  }
  void AddArgs(CLI::App& app) override {
    app.add_option("what", what_, "What to benchmark")
        ->required()
        ->check(CLI::IsMember({"raster"}));
    app.add_flag("--json", json_, "Print one JSON object per line instead of a table");
    app.add_option("--threads", threads_, "Worker threads (0 = all cores)")
        ->check(CLI::NonNegativeNumber);
    std::vector<std::string> names;
    for (const CaseSpec& c : AllCases()) names.push_back(c.name);
    app.add_option("--cases", cases_, "Cases to run (default: all)")->check(CLI::IsMember(names));
    app.add_option("--repeats", repeats_, "Timed runs per case (median reported)")
        ->check(CLI::Range(1, 100));
    app.add_option("--baseline-max-n",
                   baseline_max_n_,
                   "Run the scalar baseline only for cases with at most this many Gaussians")
        ->check(CLI::NonNegativeNumber);
  }

  int Run(const GlobalOptions&) override {
    util::ThreadLimit limit(threads_);
    const int threads = util::MaxThreads();
    const camera::AffineCamera cam = BenchCamera();
    const double peak256 = FmaPeakGflops(8);
#if defined(__AVX512F__)
    const double peak512 = FmaPeakGflops(16);
#else
    const double peak512 = 0.0;
#endif
    if (json_) {
      std::printf("%s\n",
                  nlohmann::json{{"fma_peak_gflops_avx2", peak256},
                                 {"fma_peak_gflops_avx512", peak512},
                                 {"threads", threads}}
                      .dump()
                      .c_str());
    } else {
      std::printf("FMA peak (%d threads): %.1f GFLOP/s with 256-bit vectors, %.1f with 512-bit\n",
                  threads,
                  peak256,
                  peak512);
      std::printf("%-15s %-10s %8s %3s %10s %10s %9s %9s %9s %9s %10s %10s %8s\n",
                  "case",
                  "kernel",
                  "N",
                  "thr",
                  "pairs_fwd",
                  "tile_pairs",
                  "ms_fwd",
                  "ms_bwd",
                  "cpu_fwd",
                  "cpu_bwd",
                  "Mpair/s_f",
                  "Mpair/s_b",
                  "rss_MB");
    }
    std::vector<std::string> selected = cases_;
    if (selected.empty()) {
      for (const CaseSpec& c : AllCases()) selected.push_back(c.name);
    }
    for (const CaseSpec& spec : AllCases()) {
      if (std::find(selected.begin(), selected.end(), spec.name) == selected.end()) continue;
      const splat::GaussianModel model =
          spec.converged ? ConvergedScene(spec.n, 1337) : InitialScene(spec.n, 1337);
      splat::RenderSettings fast;
      fast.background = {0.3f, 0.6f, 0.9f};
      fast.background_altitude_m = 0.0f;
      splat::RenderSettings baseline = fast;
      baseline.kernel = splat::RasterKernel::kScalar;
      baseline.tile_size = 16;
      baseline.tight_bounds = false;
      const Timing tf = TimeRaster(model, cam, fast, repeats_);
      Print(spec, "vectorized", threads, tf);
      if (spec.n <= baseline_max_n_) {
        const Timing tb = TimeRaster(model, cam, baseline, 1);
        Print(spec, "scalar16", threads, tb);
        const double speedup = (tb.ms_fwd + tb.ms_bwd) / (tf.ms_fwd + tf.ms_bwd);
        if (json_) {
          std::printf("%s\n",
                      nlohmann::json{{"case", spec.name},
                                     {"speedup_fwd_bwd_vs_scalar", speedup},
                                     {"speedup_fwd_vs_scalar", tb.ms_fwd / tf.ms_fwd}}
                          .dump()
                          .c_str());
        } else {
          std::printf("%-15s speed-up over scalar16: %.1fx forward+backward (%.1fx forward)\n",
                      spec.name.c_str(),
                      speedup,
                      tb.ms_fwd / tf.ms_fwd);
        }
      }
      std::fflush(stdout);
    }
    return 0;
  }

 private:
  void Print(const CaseSpec& spec, const char* kernel, int threads, const Timing& t) const {
    const double pps_f = t.pairs / (t.ms_fwd * 1e-3), pps_b = t.pairs / (t.ms_bwd * 1e-3);
    if (json_) {
      std::printf("%s\n",
                  nlohmann::json{{"case", spec.name},
                                 {"kernel", kernel},
                                 {"width", kRasterPx},
                                 {"height", kRasterPx},
                                 {"n_gaussians", spec.n},
                                 {"threads", threads},
                                 {"pairs_fwd", t.pairs},
                                 {"tile_pairs", t.tile_pairs},
                                 {"ms_fwd", t.ms_fwd},
                                 {"ms_bwd", t.ms_bwd},
                                 {"cpu_ms_fwd", t.cpu_ms_fwd},
                                 {"cpu_ms_bwd", t.cpu_ms_bwd},
                                 {"pairs_per_s_fwd", pps_f},
                                 {"pairs_per_s_bwd", pps_b},
                                 {"peak_rss_mb", PeakRssMb()}}
                      .dump()
                      .c_str());
    } else {
      std::printf(
          "%-15s %-10s %8zu %3d %10lld %10lld %9.1f %9.1f %9.1f %9.1f %10.1f %10.1f %8.0f\n",
          spec.name.c_str(),
          kernel,
          spec.n,
          threads,
          static_cast<long long>(t.pairs),
          static_cast<long long>(t.tile_pairs),
          t.ms_fwd,
          t.ms_bwd,
          t.cpu_ms_fwd,
          t.cpu_ms_bwd,
          pps_f * 1e-6,
          pps_b * 1e-6,
          PeakRssMb());
    }
  }

  std::string what_;
  bool json_ = false;
  int threads_ = 0;
  std::vector<std::string> cases_;
  int repeats_ = 5;
  std::size_t baseline_max_n_ = 300000;
};

}  // namespace

std::unique_ptr<Command> MakeBenchCommand() { return std::make_unique<BenchCommand>(); }

}  // namespace eogs::app
