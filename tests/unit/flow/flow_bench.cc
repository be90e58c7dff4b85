// Benchmark (not a test): cost of the flow pointing correction of one training iteration at
// JAX_068 resolution (a whole 746 × 815 view of JAX_068_001, RGB in [0, 1]), against a render
// of it shifted by (+2.5, −1.5) px: the estimate (DIS presets, phase correlation) and the warp
// forward + backward. Median wall and CPU (user + sys of the process) time of 5 repetitions,
// and the recovered shift.
//   eogs_flow_bench <path to JAX_068_001_RGB.tif>
// With a second image, a real pair instead: the observation (8-bit, /255) against a render of
// a trained model (`eogs render RUN --view NAME --what image`, Float32 in [0, 1]); the
// estimators' shifts on it show their agreement and, for a model trained on well-adjusted
// cameras, their bias.
//   eogs_flow_bench <observation.tif> <render_image.tif>
#include "flow/image_shift.h"
#include "io/raster_io.h"

#include <gdal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <malloc.h>
#include <sys/resource.h>
#include <vector>

namespace {

using eogs::util::ImageF;

double CpuMs() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return (usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) * 1e3 +
         (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) * 1e-3;
}

struct Timing {
  double wall_ms = 0;
  double cpu_ms = 0;
};

Timing Median(const std::function<void()>& f, int reps = 5) {
  std::vector<double> wall, cpu;
  for (int r = 0; r < reps; ++r) {
    const double c0 = CpuMs();
    const auto t0 = std::chrono::steady_clock::now();
    f();
    wall.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    cpu.push_back(CpuMs() - c0);
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  return {wall[reps / 2], cpu[reps / 2]};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: eogs_flow_bench <JAX_068_001_RGB.tif> [render_image.tif]\n");
    return 2;
  }
  // As `eogs train`: keep freed memory in the heap (no page faults on re-allocation).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  GDALAllRegister();
  const eogs::io::GeoRaster raster = eogs::io::ReadGeoRaster(argv[1]);
  ImageF observation = raster.data;
  for (float& v : observation.data()) v /= 255.0f;
  const bool real_pair = argc == 3;
  const ImageF render = real_pair ? eogs::io::ReadGeoRaster(argv[2]).data
                                  : eogs::flow::ApplyImageShift(observation, -2.5, 1.5);
  if (render.channels() != observation.channels() || render.width() != observation.width() ||
      render.height() != observation.height()) {
    std::fprintf(stderr, "eogs_flow_bench: the render's shape differs from the observation's\n");
    return 2;
  }
  std::printf(
      "image %d x %d x %d\n", observation.width(), observation.height(), observation.channels());
  struct Case {
    const char* name;
    eogs::flow::ShiftEstimator estimator;
    eogs::flow::DisPreset preset;
    bool mean;  // mean of the flow field instead of its median
    int refinement = -1;  // DIS variational refinement iterations, -1 = the preset's
  };
  const Case cases[] = {
      {"dis_medium", eogs::flow::ShiftEstimator::kDis, eogs::flow::DisPreset::kMedium, false},
      {"dis_medium_mean", eogs::flow::ShiftEstimator::kDis, eogs::flow::DisPreset::kMedium, true},
      {"dis_medium_vr0", eogs::flow::ShiftEstimator::kDis, eogs::flow::DisPreset::kMedium, false, 0},
      {"dis_fast", eogs::flow::ShiftEstimator::kDis, eogs::flow::DisPreset::kFast, false},
      {"dis_fast_vr0", eogs::flow::ShiftEstimator::kDis, eogs::flow::DisPreset::kFast, false, 0},
      {"dis_ultrafast", eogs::flow::ShiftEstimator::kDis, eogs::flow::DisPreset::kUltrafast, false},
      {"phase_correlate",
       eogs::flow::ShiftEstimator::kPhaseCorrelate,
       eogs::flow::DisPreset::kMedium,
       false},
      {"ecc", eogs::flow::ShiftEstimator::kEcc, eogs::flow::DisPreset::kMedium, false},
  };
  for (const Case& c : cases) {
    eogs::flow::ShiftOptions o;
    o.estimator = c.estimator;
    o.dis_preset = c.preset;
    if (c.mean) o.reduction = eogs::flow::ShiftReduction::kMean;
    o.dis_refinement_iterations = c.refinement;
    eogs::flow::ImageShift s;
    const Timing t = Median([&] { s = eogs::flow::EstimateImageShift(observation, render, o); });
    std::printf("%-16s wall %7.1f ms  cpu %7.1f ms  shift (%+.3f, %+.3f) px  %s\n",
                c.name,
                t.wall_ms,
                t.cpu_ms,
                s.dx_px,
                s.dy_px,
                real_pair ? "(real pair)" : "(true +2.5, -1.5)");
  }
  ImageF grad(observation.channels(), observation.height(), observation.width());
  const Timing warp = Median([&] {
    const ImageF w = eogs::flow::ApplyImageShift(render, 2.5, -1.5);
    eogs::flow::ApplyImageShiftBackward(w, 2.5, -1.5, &grad);
  });
  std::printf("warp fwd+bwd     wall %7.1f ms  cpu %7.1f ms\n", warp.wall_ms, warp.cpu_ms);
  return 0;
}
