#include "synth/render.h"

#include "synth/random.h"
#include "util/error.h"
#include "util/parallel.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <vector>

namespace eogs::synth {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr int kBlock = 8;  // cells per side of a block of the max-height pyramid

// Max heights per block of kBlock x kBlock cells, including the one-cell apron bilinear
// interpolation reads, then dilated by one block: any segment that starts in block b and moves
// at most kBlock cells horizontally stays under DilatedMax(b) unless it can hit the surface.
class BlockMax {
 public:
  explicit BlockMax(const Scene& scene)
      : bcols_((scene.cols + kBlock - 1) / kBlock), brows_((scene.rows + kBlock - 1) / kBlock) {
    std::vector<float> raw(static_cast<std::size_t>(bcols_) * brows_, -1e30f);
    for (int r = 0; r < scene.rows; ++r) {
      for (int c = 0; c < scene.cols; ++c) {
        const float h = scene.height_m.at(0, r, c);
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) {
            const int br = std::clamp((r + dr) / kBlock, 0, brows_ - 1);
            const int bc = std::clamp((c + dc) / kBlock, 0, bcols_ - 1);
            float& m = raw[static_cast<std::size_t>(br) * bcols_ + bc];
            m = std::max(m, h);
          }
      }
    }
    raw_ = raw;
    max_.assign(raw.size(), -1e30f);
    for (int br = 0; br < brows_; ++br)
      for (int bc = 0; bc < bcols_; ++bc) {
        float m = -1e30f;
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) {
            const int r = std::clamp(br + dr, 0, brows_ - 1),
                      c = std::clamp(bc + dc, 0, bcols_ - 1);
            m = std::max(m, raw[static_cast<std::size_t>(r) * bcols_ + c]);
          }
        max_[static_cast<std::size_t>(br) * bcols_ + bc] = m;
      }
  }
  // Positions outside the domain read the nearest edge block (the height field is clamped).
  float At(double col, double row) const { return max_[Index(col, row)]; }
  // The block's own maximum (with the apron): no point of the block is above it.
  float OwnAt(double col, double row) const { return raw_[Index(col, row)]; }

 private:
  std::size_t Index(double col, double row) const {
    const int bc = std::clamp(static_cast<int>(std::floor(col / kBlock)), 0, bcols_ - 1);
    const int br = std::clamp(static_cast<int>(std::floor(row / kBlock)), 0, brows_ - 1);
    return static_cast<std::size_t>(br) * bcols_ + bc;
  }

  int bcols_, brows_;
  std::vector<float> raw_;  // [brows, bcols] per-block maxima
  std::vector<float> max_;  // [brows, bcols] dilated by one block
};

// A ray in cell coordinates parametrised by height: position(z) = base + (z - base_z) * slope.
struct HeightRay {
  Eigen::Vector2d base;  // (col, row) at z = base_z
  double base_z;
  Eigen::Vector2d slope;  // d(col, row) / dz
  Eigen::Vector2d At(double z) const { return base + (z - base_z) * slope; }
};

// First point where the ray, moving from z_start towards z_end (down when z_end < z_start),
// meets the surface (ray z <= surface height). Returns false when it does not before z_end.
bool Intersect(const Scene& scene,
               const BlockMax& blocks,
               const HeightRay& ray,
               double z_start,
               double z_end,
               double* z_hit) {
  const double dir = z_end < z_start ? -1.0 : 1.0;
  const double horizontal = ray.slope.norm();  // cells per metre of height
  const double coarse = std::min(4.0, horizontal > 0 ? kBlock / horizontal : 4.0);
  const double fine = std::min(0.5, horizontal > 0 ? 1.0 / horizontal : 0.5);  // <= 1 cell
  auto below = [&](double z) {
    const Eigen::Vector2d p = ray.At(z);
    return z <= blocks.OwnAt(p.x(), p.y()) && z <= scene.HeightAt(p.x(), p.y());
  };
  double z = z_start;
  if (below(z)) {
    *z_hit = z;
    return true;
  }
  while ((z_end - z) * dir > 0) {
    const double z_next = (std::abs(z_end - z) < coarse) ? z_end : z + dir * coarse;
    const Eigen::Vector2d p = ray.At(z);
    if (std::min(z, z_next) <= blocks.At(p.x(), p.y())) {
      double prev = z;
      const int steps = std::max(1, static_cast<int>(std::ceil(std::abs(z_next - z) / fine)));
      for (int s = 1; s <= steps; ++s) {
        const double zs = z + (z_next - z) * s / steps;
        if (below(zs)) {
          double lo = prev, hi = zs;         // lo above the surface, hi below
          for (int it = 0; it < 14; ++it) {  // 2^-14 of a step
            const double mid = 0.5 * (lo + hi);
            (below(mid) ? hi : lo) = mid;
          }
          *z_hit = hi;
          return true;
        }
        prev = zs;
      }
    }
    z = z_next;
  }
  return false;
}

template <typename T>
T Bilinear(const util::ImageF& image, int channel, double col, double row) {
  col = std::clamp(col, 0.0, image.width() - 1.0);
  row = std::clamp(row, 0.0, image.height() - 1.0);
  const int c0 = std::min(static_cast<int>(col), image.width() - 2);
  const int r0 = std::min(static_cast<int>(row), image.height() - 2);
  const double tc = col - c0, tr = row - r0;
  return static_cast<T>(
      (image.at(channel, r0, c0) * (1 - tc) + image.at(channel, r0, c0 + 1) * tc) * (1 - tr) +
      (image.at(channel, r0 + 1, c0) * (1 - tc) + image.at(channel, r0 + 1, c0 + 1) * tc) * tr);
}

}  // namespace

util::ImageF DateAlbedo(const Scene& scene, std::uint64_t date_seed) {
  util::ImageF albedo = scene.albedo;
  Rng rng(HashCombine(date_seed, 0xCA75));
  // Vegetation tone: a date-wide greenness and brightness change.
  const double green = 1.0 + 0.12 * rng.Normal(), bright = 1.0 + 0.08 * rng.Normal();
  for (int r = 0; r < scene.rows; ++r)
    for (int c = 0; c < scene.cols; ++c) {
      const auto m = static_cast<Material>(scene.material.at(0, r, c));
      if (m != Material::kGrass && m != Material::kTree) continue;
      albedo.at(0, r, c) *= static_cast<float>(bright);
      albedo.at(1, r, c) *= static_cast<float>(bright * green);
      albedo.at(2, r, c) *= static_cast<float>(bright);
    }
  // Parked cars (flat: albedo only, the truth heights do not change between dates).
  static const float kCarColours[][3] = {{0.7f, 0.7f, 0.72f},
                                         {0.05f, 0.05f, 0.06f},
                                         {0.5f, 0.08f, 0.06f},
                                         {0.12f, 0.18f, 0.4f},
                                         {0.35f, 0.35f, 0.36f},
                                         {0.8f, 0.8f, 0.78f}};
  for (const ParkingStall& stall : scene.stalls) {
    if (rng.Uniform() > 0.6) continue;
    const float* colour = kCarColours[rng.Int(0, 5)];
    const int c0 = static_cast<int>(std::ceil(scene.ColOfEasting(stall.west_m)));
    const int c1 = static_cast<int>(std::floor(scene.ColOfEasting(stall.east_m)));
    const int r0 = static_cast<int>(std::ceil(scene.RowOfNorthing(stall.north_m)));
    const int r1 = static_cast<int>(std::floor(scene.RowOfNorthing(stall.south_m)));
    for (int r = std::max(0, r0); r <= std::min(scene.rows - 1, r1); ++r)
      for (int c = std::max(0, c0); c <= std::min(scene.cols - 1, c1); ++c)
        for (int b = 0; b < 3; ++b) albedo.at(b, r, c) = colour[b];
  }
  return albedo;
}

RenderedView RenderView(const Scene& scene,
                        const util::ImageF& albedo,
                        const PushbroomCamera& camera,
                        const CellFromEnu& cell_from_enu,
                        const Illumination& sun,
                        const SensorResponse& sensor,
                        const RenderOptions& options,
                        const util::ProgressFn& progress) {
  const BlockMax blocks(scene);
  const int width = camera.width, height = camera.height;
  RenderedView out;
  out.pan = util::Image<std::uint16_t>(1, height, width);
  if (options.rgb) out.rgb = util::Image<std::uint16_t>(3, height, width);

  // Sun direction in cell coordinates (as a height ray slope) and in the metric scene frame
  // (easting, northing, up) for shading.
  const double az = sun.sun_azimuth_deg * kDegToRad, el = sun.sun_elevation_deg * kDegToRad;
  const Eigen::Vector3d sun_enu(
      std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
  const Eigen::Vector3d sun_cell = cell_from_enu.linear * sun_enu;
  const Eigen::Vector2d sun_slope = sun_cell.head<2>() / sun_cell.z();
  const Eigen::Vector3d sun_metric =
      Eigen::Vector3d(sun_cell.x() * scene.cell_m, -sun_cell.y() * scene.cell_m, sun_cell.z())
          .normalized();
  const double z_top = scene.max_height_m + 1.0, z_bottom = scene.min_height_m - 1.0;
  const int ss = options.supersampling;

  std::atomic<int> rows_done{0};
  std::atomic<long> shadowed{0}, hits{0};
  std::atomic<bool> cancelled{false};
  std::mutex progress_mutex;  // the callback need not be thread-safe
  util::ParallelFor(static_cast<std::size_t>(height), 4, [&](std::size_t begin, std::size_t end) {
    for (std::size_t row = begin; row < end; ++row) {
      if (cancelled.load()) return;
      Rng noise(HashCombine(options.noise_seed, row));
      long row_shadowed = 0, row_hits = 0;
      for (int col = 0; col < width; ++col) {
        double radiance[3] = {0, 0, 0};
        double pan_radiance = 0;
        for (int sy = 0; sy < ss; ++sy) {
          for (int sx = 0; sx < ss; ++sx) {
            const double c = col + (sx + 0.5) / ss - 0.5 - options.pointing_col_px;
            const double r =
                static_cast<double>(row) + (sy + 0.5) / ss - 0.5 - options.pointing_row_px;
            Eigen::Vector3d o, d;
            camera.Ray(c, r, &o, &d);
            const Eigen::Vector3d oc = cell_from_enu.linear * o + cell_from_enu.offset;
            const Eigen::Vector3d dc = cell_from_enu.linear * d;
            const HeightRay ray{oc.head<2>(), oc.z(), dc.head<2>() / dc.z()};
            double z = z_bottom;
            if (!Intersect(scene, blocks, ray, z_top, z_bottom, &z)) z = z_bottom;
            const Eigen::Vector2d p = ray.At(z);
            // Surface normal of the bilinear height field (central differences, half a cell).
            const double dh_dc =
                scene.HeightAt(p.x() + 0.5, p.y()) - scene.HeightAt(p.x() - 0.5, p.y());
            const double dh_dr =
                scene.HeightAt(p.x(), p.y() + 0.5) - scene.HeightAt(p.x(), p.y() - 0.5);
            const Eigen::Vector3d normal =
                Eigen::Vector3d(-dh_dc / scene.cell_m, dh_dr / scene.cell_m, 1.0).normalized();
            // Cast shadow: march from just above the hit towards the sun.
            const HeightRay to_sun{p, z, sun_slope};
            double z_block = 0;
            const bool lit = !Intersect(scene, blocks, to_sun, z + 0.05, z_top, &z_block);
            row_shadowed += lit ? 0 : 1;
            ++row_hits;
            const double irradiance =
                (lit ? sun.sun_irradiance * std::max(0.0, normal.dot(sun_metric)) : 0.0) +
                sun.sky_irradiance * 0.5 * (1.0 + normal.z());
            double a[3];
            for (int b = 0; b < 3; ++b) a[b] = Bilinear<double>(albedo, b, p.x(), p.y());
            pan_radiance += irradiance * PanFromRgb(static_cast<float>(a[0]),
                                                    static_cast<float>(a[1]),
                                                    static_cast<float>(a[2]));
            if (options.rgb)
              for (int b = 0; b < 3; ++b) radiance[b] += irradiance * a[b];
          }
        }
        const double inv = 1.0 / (ss * ss);
        auto to_dn = [&](double l) {
          const double signal = sensor.gain_dn * l * inv;
          const double sigma = std::sqrt(sensor.read_noise_dn * sensor.read_noise_dn +
                                         sensor.shot_noise * std::max(0.0, signal));
          const double dn = std::round(signal + sensor.offset_dn + sigma * noise.Normal());
          return static_cast<std::uint16_t>(
              std::clamp(dn, 0.0, static_cast<double>(sensor.max_dn)));
        };
        out.pan.at(0, static_cast<int>(row), col) = to_dn(pan_radiance);
        if (options.rgb)
          for (int b = 0; b < 3; ++b)
            out.rgb.at(b, static_cast<int>(row), col) = to_dn(radiance[b]);
      }
      shadowed += row_shadowed;
      hits += row_hits;
      const int done = ++rows_done;
      if (progress && (done % 32 == 0 || done == height)) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        if (!progress(static_cast<double>(done) / height, "render")) cancelled = true;
      }
    }
  });
  if (cancelled.load()) throw Error("synth: rendering cancelled");
  out.shadow_fraction = hits > 0 ? static_cast<double>(shadowed) / hits : 0.0;
  return out;
}

}  // namespace eogs::synth
