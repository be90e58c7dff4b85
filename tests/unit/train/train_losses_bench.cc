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
#include <functional>
#include <malloc.h>
#include <vector>

namespace {

using eogs::util::ImageF;

ImageF Random(int c, int h, int w, double lo, double hi, eogs::train::Rng* rng) {
  ImageF img(c, h, w);
  for (float& x : img.data()) x = static_cast<float>(rng->Uniform(lo, hi));
  return img;
}

double MedianMs(const std::function<void()>& f, int reps = 5) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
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
  std::printf("phase (800x800, d=3, %d threads)            median ms\n", eogs::util::MaxThreads());
  std::printf("photometric fwd+bwd (L1 + SSIM)             %8.1f\n",
              MedianMs([&] { PhotometricLoss(raw, target, 0.2, {}, 1.0, &grad); }));
  std::printf("shadow factor fwd                           %8.1f\n",
              MedianMs([&] { ShadowFactor(alt, sun, m, &l); }));
  std::printf("shadow factor bwd                           %8.1f\n",
              MedianMs([&] { ShadowFactorBackward(alt, sun, m, l, &ga, &gs); }));
  std::printf("appearance fwd+bwd                          %8.1f\n", MedianMs([&] {
                ApplyAppearance(app, raw, &l, &shaded);
                ApplyAppearanceBackward(app, raw, &l, shaded, &grad, &gl, &ag);
              }));
  std::printf("shadow entropy fwd+bwd                      %8.1f\n",
              MedianMs([&] { ShadowEntropyLoss(l, 0.01, &gl); }));
  ViewConsistencyOptions vc;
  vc.delta_u = 0.005;
  vc.delta_v = -0.004;
  ImageF gp(3, h, w), gpa(1, h, w);
  std::printf("view consistency fwd+bwd                    %8.1f\n", MedianMs([&] {
                ViewConsistencyLoss(
                    raw, alt, raw, palt, vc, ViewConsistencyGrads<float>{&grad, &ga, &gp, &gpa});
              }));
  return 0;
}
