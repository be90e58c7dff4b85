// Benchmark (not a test): wall time of the training-loss phase on JAX_068-sized views
// (800 × 800 px, d = 3, sun raster 1600 × 1600), median of several repetitions.
//   eogs_train_losses_bench [threads]
#include "train/appearance.h"
#include "train/losses.h"
#include "train/rng.h"
#include "train/view_consistency.h"
#include "util/parallel.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <malloc.h>
#include <string>
#include <vector>

namespace {

using eogs::util::ImageF;

ImageF Random(int c, int h, int w, double lo, double hi, eogs::train::Rng* rng) {
  ImageF img(c, h, w);
  for (float& x : img.data()) x = static_cast<float>(rng->Uniform(lo, hi));
  return img;
}

double ProcessCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double Median(std::vector<double> t) {
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// "wall ms  cpu ms  min wall ms" over `reps` runs: medians, and the fastest run (the steadiest
// figure on a shared or virtual machine). CPU time adds all threads of the process.
std::string MedianMs(const std::function<void()>& f, int reps = 15) {
  std::vector<double> wall, cpu;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = ProcessCpuMs();
    f();
    cpu.push_back(ProcessCpuMs() - c0);
    wall.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  char text[64];
  std::snprintf(text,
                sizeof text,
                "%8.1f %8.1f %8.1f",
                Median(wall),
                Median(cpu),
                *std::min_element(wall.begin(), wall.end()));
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace eogs::train;
  // As `eogs train`: keep freed memory in the heap (no page faults on re-allocation).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  eogs::util::ThreadLimit limit(argc > 1 ? std::atoi(argv[1]) : 0);
  const int h = 800, w = 800;
  Rng rng(1);
  const ImageF raw = Random(3, h, w, 0, 1, &rng), target = Random(3, h, w, 0, 1, &rng);
  const ImageF alt = Random(1, h, w, 0, 10, &rng), sun = Random(1, 2 * h, 2 * w, 0, 12, &rng);
  const ImageF palt = Random(1, h, w, 0, 10, &rng);
  ShadowMapping m;
  m.q_u = 0.002;
  m.q_v = -0.001;
  ImageF grad(3, h, w), l, shaded, gl(1, h, w), ga(1, h, w), gs(1, 2 * h, 2 * w);
  const ViewAppearance app = ViewAppearance::Identity(3);
  AppearanceGrads ag = AppearanceGrads::ZerosLike(app);
  std::printf("phase (800x800, d=3, %d threads)            wall ms   cpu ms  min ms\n",
              eogs::util::MaxThreads());
  std::printf("photometric fwd+bwd (L1 + SSIM)             %s\n",
              MedianMs([&] { PhotometricLoss(raw, target, 0.2, {}, 1.0, &grad); }).c_str());
  const SsimTargetMoments<float> moments = ComputeSsimTargetMoments(target);
  std::printf(
      "  same, cached target moments (training)    %s\n",
      MedianMs([&] { PhotometricLoss(raw, target, 0.2, {}, 1.0, &grad, &moments); }).c_str());
  std::printf("shadow factor fwd                           %s\n",
              MedianMs([&] { ShadowFactor(alt, sun, m, &l); }).c_str());
  std::printf("shadow factor bwd                           %s\n",
              MedianMs([&] { ShadowFactorBackward(alt, sun, m, l, &ga, &gs); }).c_str());
  std::printf("appearance fwd+bwd                          %s\n",
              MedianMs([&] {
                ApplyAppearance(app, raw, &l, &shaded);
                ApplyAppearanceBackward(app, raw, &l, shaded, &grad, &gl, &ag);
              }).c_str());
  std::printf("shadow entropy fwd+bwd                      %s\n",
              MedianMs([&] { ShadowEntropyLoss(l, 0.01, &gl); }).c_str());
  ViewConsistencyOptions vc;
  vc.delta_u = 0.005;
  vc.delta_v = -0.004;
  ImageF gp(3, h, w), gpa(1, h, w);
  std::printf("view consistency fwd+bwd                    %s\n",
              MedianMs([&] {
                ViewConsistencyLoss(
                    raw, alt, raw, palt, vc, ViewConsistencyGrads<float>{&grad, &ga, &gp, &gpa});
              }).c_str());
  return 0;
}
