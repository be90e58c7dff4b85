#include "fusion/tsdf_volume.h"

#include "camera/pixel_convention.h"
#include "fusion/marching_cubes.h"
#include "util/error.h"
#include "util/parallel.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_set>

namespace eogs::fusion {
namespace {

constexpr int kB = TsdfVolume::kBlockSize;

// Bilinear sample with the pixel-centre convention and edge clamping; NaN when a contributing
// sample is NaN. *spread (if given) = max − min of the four taps.
float Bilinear(const util::ImageF& image, double px, double py, double* spread = nullptr) {
  const int w = image.width(), h = image.height();
  px = std::clamp(px, 0.0, w - 1.0);
  py = std::clamp(py, 0.0, h - 1.0);
  const int x0 = std::min(static_cast<int>(px), w - 1), y0 = std::min(static_cast<int>(py), h - 1);
  const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
  const double fx = px - x0, fy = py - y0;
  const float* p = image.plane(0);
  const double v00 = p[static_cast<std::size_t>(y0) * w + x0];
  const double v01 = p[static_cast<std::size_t>(y0) * w + x1];
  const double v10 = p[static_cast<std::size_t>(y1) * w + x0];
  const double v11 = p[static_cast<std::size_t>(y1) * w + x1];
  if (spread != nullptr) *spread = std::max({v00, v01, v10, v11}) - std::min({v00, v01, v10, v11});
  return static_cast<float>((1 - fy) * ((1 - fx) * v00 + fx * v01) +
                            fy * ((1 - fx) * v10 + fx * v11));
}

// One view prepared for integration.
struct PreparedView {
  const AltitudeView* view;
  RangeImage range;
  Eigen::Matrix3d a_inv;
  double ray_m_per_altitude_m;  // |s·A⁻¹e₃|: metres along the viewing ray per metre of altitude
};

}  // namespace

void TsdfOptions::Check() const {
  auto fail = [](const char* field, double value, const char* expected) {
    std::ostringstream msg;
    msg << "fusion: invalid TSDF option; expected " << expected << " (" << field << "=" << value
        << ")";
    throw ConfigError(msg.str());
  };
  if (!(voxel_m > 0) || !std::isfinite(voxel_m)) fail("voxel_m", voxel_m, "a positive size");
  if (!(max_altitude_jump_m >= 0)) {
    fail("max_altitude_jump_m", max_altitude_jump_m, ">= 0 (0 = off)");
  }
  if (!(truncation_factor >= 1) || !std::isfinite(truncation_factor)) {
    fail("truncation_factor", truncation_factor, ">= 1 voxel");
  }
}

VolumeBounds SceneVolumeBounds(const Eigen::Vector3d& min_world,
                               const Eigen::Vector3d& max_world,
                               double scale_m,
                               const Eigen::Vector3d& center_utm,
                               double voxel_m) {
  VolumeBounds b;
  b.min_m = min_world * scale_m;
  b.max_m = max_world * scale_m;
  for (int axis = 0; axis < 2; ++axis) {
    const double utm_min = center_utm[axis] + b.min_m[axis];
    b.min_m[axis] = std::floor(utm_min / voxel_m) * voxel_m - center_utm[axis];
  }
  return b;
}

TsdfVolume::TsdfVolume(const TsdfOptions& options, const VolumeBounds& bounds, double scale_m)
    : options_(options), bounds_(bounds), scale_m_(scale_m) {
  options_.Check();
  const Eigen::Vector3d extent = bounds.max_m - bounds.min_m;
  if (!(extent.minCoeff() > 0) || !extent.allFinite() || !(scale_m > 0)) {
    std::ostringstream msg;
    msg << "fusion: empty TSDF volume; expected max > min on every axis and a positive scale "
           "(extent_m="
        << extent.transpose() << ", scale_m=" << scale_m << ")";
    throw ConfigError(msg.str());
  }
  // METHOD §8.2: floor(extent / voxel) + 1 voxels per axis.
  for (int axis = 0; axis < 3; ++axis) {
    dims_[axis] = static_cast<int>(std::floor(extent[axis] / options_.voxel_m)) + 1;
    block_dims_[axis] = (dims_[axis] + kB - 1) / kB;
  }
  const std::size_t columns = static_cast<std::size_t>(dims_.x()) * dims_.y();
  top_occupied_.assign(columns, -1);
  top_allocated_.assign(columns, -1);
  observed_.assign(columns, 0);
}

int TsdfVolume::FindBlock(int bx, int by, int bz) const {
  const auto it = block_index_.find(BlockKey(bx, by, bz));
  return it == block_index_.end() ? -1 : it->second;
}

int TsdfVolume::AllocateBlock(int bx, int by, int bz) {
  const auto [it, inserted] =
      block_index_.try_emplace(BlockKey(bx, by, bz), static_cast<int>(block_keys_.size()));
  if (inserted) {
    block_keys_.emplace_back(bx, by, bz);
    voxels_.resize(voxels_.size() + kBlockVoxels);
  }
  return it->second;
}

const TsdfVolume::Voxel* TsdfVolume::StoredVoxel(int i, int j, int k) const {
  const int block = FindBlock(i / kB, j / kB, k / kB);
  if (block < 0) return nullptr;
  return &voxels_[static_cast<std::size_t>(block) * kBlockVoxels + ((k % kB) * kB + (j % kB)) * kB +
                  (i % kB)];
}

TsdfVolume::Voxel TsdfVolume::At(int i, int j, int k) const {
  if (const Voxel* v = StoredVoxel(i, j, k)) return *v;
  if (priors_applied_ && (k == 0 || k < top_occupied_[Column(i, j)])) return Voxel{-1.0f, 1.0f};
  return Voxel{};
}

void TsdfVolume::SetVoxelForTest(int i, int j, int k, Voxel value) {
  EOGS_CHECK(i >= 0 && j >= 0 && k >= 0 && i < dims_.x() && j < dims_.y() && k < dims_.z());
  const int block = AllocateBlock(i / kB, j / kB, k / kB);
  voxels_[static_cast<std::size_t>(block) * kBlockVoxels + ((k % kB) * kB + (j % kB)) * kB +
          (i % kB)] = value;
}

void TsdfVolume::Integrate(const std::vector<AltitudeView>& views) {
  EOGS_CHECK(block_keys_.empty() && !priors_applied_);
  const double mu = options_.truncation_m();
  std::vector<PreparedView> prepared;
  prepared.reserve(views.size());
  for (const AltitudeView& view : views) {
    PreparedView p{&view, BuildRangeImage(view), view.camera.A.inverse(), 0.0};
    p.ray_m_per_altitude_m = (scale_m_ * p.a_inv.col(2)).norm();
    prepared.push_back(std::move(p));
  }

  // 1. Allocation: every block a viewing ray crosses within μ + one voxel of its surface point.
  // Per-chunk key sets, merged in chunk order (deterministic block numbering).
  for (const PreparedView& p : prepared) {
    const util::ImageF& alt = p.view->altitude_m;
    const int w = alt.width(), h = alt.height();
    const double half_band_alt_m = (mu + options_.voxel_m) / p.ray_m_per_altitude_m;
    const double step_alt_m = 0.5 * options_.voxel_m / p.ray_m_per_altitude_m;
    const Eigen::Vector3d ray_per_alt_m = scale_m_ * p.a_inv.col(2);  // metric, per altitude m
    const std::size_t grain = 16;
    std::vector<std::vector<std::uint64_t>> chunk_keys(util::NumChunks(h, grain));
    util::ParallelFor(h, grain, [&](std::size_t begin, std::size_t end) {
      std::unordered_set<std::uint64_t> keys;
      for (int r = static_cast<int>(begin); r < static_cast<int>(end); ++r) {
        for (int c = 0; c < w; ++c) {
          const float a = alt.at(0, r, c);
          if (!std::isfinite(a) || !(p.range.weight.at(0, r, c) > 0)) continue;
          const Eigen::Vector3d surface = scale_m_ * UnprojectPixel(p.view->camera, c, r, a);
          std::uint64_t last = ~std::uint64_t{0};
          for (double da = -half_band_alt_m; da <= half_band_alt_m + 1e-9; da += step_alt_m) {
            const Eigen::Vector3d x =
                (surface + da * ray_per_alt_m - bounds_.min_m) / options_.voxel_m;
            const int vi = static_cast<int>(std::floor(x.x()));
            const int vj = static_cast<int>(std::floor(x.y()));
            const int vk = static_cast<int>(std::floor(x.z()));
            if (vi < 0 || vj < 0 || vk < 0 || vi >= dims_.x() || vj >= dims_.y() ||
                vk >= dims_.z()) {
              continue;
            }
            const std::uint64_t key = BlockKey(vi / kB, vj / kB, vk / kB);
            if (key != last) keys.insert(key);
            last = key;
          }
        }
      }
      std::vector<std::uint64_t> sorted(keys.begin(), keys.end());
      std::sort(sorted.begin(), sorted.end());
      chunk_keys[begin / grain] = std::move(sorted);
    });
    for (const auto& keys : chunk_keys) {
      for (std::uint64_t key : keys) {
        const int bx = static_cast<int>(key % block_dims_.x());
        const int by = static_cast<int>((key / block_dims_.x()) % block_dims_.y());
        const int bz = static_cast<int>(key / block_dims_.x() / block_dims_.y());
        AllocateBlock(bx, by, bz);
      }
    }
  }

  // 2. Integration (METHOD §8.4), each block by one task: race-free.
  const double max_jump = options_.max_altitude_jump_m;
  util::ParallelFor(block_keys_.size(), 16, [&](std::size_t begin, std::size_t end) {
    for (std::size_t b = begin; b < end; ++b) {
      const Eigen::Vector3i base = block_keys_[b] * kB;
      Voxel* block = &voxels_[b * kBlockVoxels];
      for (int z = 0; z < kB; ++z) {
        for (int y = 0; y < kB; ++y) {
          for (int x = 0; x < kB; ++x) {
            const Eigen::Vector3d center = VoxelCenter(base.x() + x, base.y() + y, base.z() + z);
            const Eigen::Vector3d x_world = center / scale_m_;
            Voxel& voxel = block[(z * kB + y) * kB + x];
            double weight_sum = voxel.weight;
            double tsdf_sum = static_cast<double>(voxel.weight) * voxel.tsdf;
            for (const PreparedView& p : prepared) {
              const camera::AffineCamera& cam = p.view->camera;
              const Eigen::Vector3d uva = cam.Project(x_world);
              if (!(std::abs(uva.x()) <= 1.0 && std::abs(uva.y()) <= 1.0)) continue;
              const double px = camera::PixelFromNormalized(uva.x(), cam.width);
              const double py = camera::PixelFromNormalized(uva.y(), cam.height);
              double spread = 0;
              const float a_img = Bilinear(p.view->altitude_m, px, py, &spread);
              // Optional: no observation from a blend of both sides of an occlusion edge.
              if (max_jump > 0 && spread > max_jump) continue;
              const float w = Bilinear(p.range.weight, px, py);
              // Zero-weight (or undefined) observations are ignored: no 0/0.
              if (!std::isfinite(a_img) || !(w > 0)) continue;
              // Distance along the slanted ray, positive above the surface.
              const double sdf = (uva.z() - a_img) * p.ray_m_per_altitude_m;
              if (sdf < -mu) continue;
              const double t = std::min(1.0, sdf / mu);
              weight_sum += w;
              tsdf_sum += w * t;
            }
            if (weight_sum > 0) {
              voxel.weight = static_cast<float>(weight_sum);
              voxel.tsdf = static_cast<float>(tsdf_sum / weight_sum);
            }
          }
        }
      }
    }
  });
  SummarizeColumns();
  if (options_.apply_priors) ApplyPriors();
}

void TsdfVolume::SummarizeColumns() {
  std::fill(top_occupied_.begin(), top_occupied_.end(), -1);
  std::fill(top_allocated_.begin(), top_allocated_.end(), -1);
  std::fill(observed_.begin(), observed_.end(), 0);
  // Serial over blocks: columns are shared between the blocks of a block column.
  for (std::size_t b = 0; b < block_keys_.size(); ++b) {
    const Eigen::Vector3i base = block_keys_[b] * kB;
    const Voxel* block = &voxels_[b * kBlockVoxels];
    for (int y = 0; y < kB; ++y) {
      for (int x = 0; x < kB; ++x) {
        const int i = base.x() + x, j = base.y() + y;
        if (i >= dims_.x() || j >= dims_.y()) continue;
        const std::size_t col = Column(i, j);
        for (int z = 0; z < kB; ++z) {
          const int k = base.z() + z;
          if (k >= dims_.z()) break;
          const Voxel& v = block[(z * kB + y) * kB + x];
          top_allocated_[col] = std::max(top_allocated_[col], k);
          if (v.tsdf <= 0) top_occupied_[col] = std::max(top_occupied_[col], k);
          if (v.weight > 0) observed_[col] = 1;
        }
      }
    }
  }
}

void TsdfVolume::ApplyPriors() {
  EOGS_CHECK(!priors_applied_);
  // Step 1 masks (before any edit): untouched = W == 0 ∧ T == 1, occ = T ≤ 0; unallocated
  // voxels are untouched. Step 3 decisions are taken on them before anything is written.
  auto occupied_before = [this](int i, int j, int k) {
    if (i < 0 || j < 0 || k < 0 || i >= dims_.x() || j >= dims_.y() || k >= dims_.z()) {
      return false;
    }
    const Voxel* v = StoredVoxel(i, j, k);
    return v != nullptr && v->tsdf <= 0;
  };
  std::vector<std::vector<int>> isolated(block_keys_.size());  // voxel offsets in each block
  util::ParallelFor(block_keys_.size(), 16, [&](std::size_t begin, std::size_t end) {
    for (std::size_t b = begin; b < end; ++b) {
      const Eigen::Vector3i base = block_keys_[b] * kB;
      for (int o = 0; o < kBlockVoxels; ++o) {
        const int i = base.x() + o % kB, j = base.y() + (o / kB) % kB, k = base.z() + o / (kB * kB);
        if (!occupied_before(i, j, k)) continue;
        int count = 0;
        for (int dz = -1; dz <= 1 && count < 2; ++dz) {
          for (int dy = -1; dy <= 1; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) count += occupied_before(i + dx, j + dy, k + dz);
          }
        }
        if (count == 1) isolated[b].push_back(o);
      }
    }
  });
  // Edits, each block by one task. Bottom-up fill: untouched voxels strictly below the column's
  // highest occupied voxel (step-1 mask, isolated ones included) become occupied; the unallocated
  // ones are filled implicitly by At(). Floor: k = 0 occupied.
  util::ParallelFor(block_keys_.size(), 16, [&](std::size_t begin, std::size_t end) {
    for (std::size_t b = begin; b < end; ++b) {
      const Eigen::Vector3i base = block_keys_[b] * kB;
      Voxel* block = &voxels_[b * kBlockVoxels];
      for (int o = 0; o < kBlockVoxels; ++o) {
        const int i = base.x() + o % kB, j = base.y() + (o / kB) % kB, k = base.z() + o / (kB * kB);
        if (i >= dims_.x() || j >= dims_.y() || k >= dims_.z()) continue;
        Voxel& v = block[o];
        const bool untouched = v.weight == 0 && v.tsdf == 1;
        if (untouched && k < top_occupied_[Column(i, j)]) v = Voxel{-1.0f, 1.0f};
      }
      for (int o : isolated[b]) block[o] = Voxel{};
      if (base.z() == 0) {
        for (int o = 0; o < kB * kB; ++o) block[o] = Voxel{-1.0f, 1.0f};
      }
    }
  });
  priors_applied_ = true;
}

ColumnSurface TsdfVolume::Surface(int i, int j) const {
  ColumnSurface s;
  const std::size_t col = Column(i, j);
  s.observed = observed_[col] != 0;
  // Above max(top allocated, fill top) every voxel is untouched (T = 1).
  int k = std::min(dims_.z() - 1, std::max(top_allocated_[col], top_occupied_[col]) + 1);
  Voxel above = At(i, j, k);
  for (; k >= 0; --k) {
    const Voxel v = At(i, j, k);
    if (v.tsdf < 0 && above.tsdf >= 0) {
      // Linear zero crossing between the centres of k and k + 1.
      const double fraction = v.tsdf / (v.tsdf - above.tsdf);
      s.z_m = VoxelCenter(i, j, k).z() + fraction * options_.voxel_m;
      s.weight = v.weight;
      return s;
    }
    above = v;
  }
  s.observed = false;  // no occupied voxel at all (priors off, nothing seen below free space)
  return s;
}

mesh::TriangleMesh TsdfVolume::ExtractMesh() const {
  // Per column: the first k whose value is not negative (all below are inside) and the last k
  // that can differ from untouched.
  const std::size_t columns = static_cast<std::size_t>(dims_.x()) * dims_.y();
  std::vector<int> solid_top(columns), top(columns);
  util::ParallelFor(dims_.y(), 8, [&](std::size_t begin, std::size_t end) {
    for (int j = static_cast<int>(begin); j < static_cast<int>(end); ++j) {
      for (int i = 0; i < dims_.x(); ++i) {
        const std::size_t col = Column(i, j);
        top[col] = std::max({top_allocated_[col], top_occupied_[col], 0});
        int k = 0;
        if (priors_applied_) {
          // Unallocated voxels below the fill top are inside; start at the lowest allocated one.
          int lowest_allocated = top_occupied_[col];
          for (int bz = 0; bz * kB <= top[col]; ++bz) {
            if (FindBlock(i / kB, j / kB, bz) >= 0) {
              lowest_allocated = std::min(lowest_allocated, bz * kB);
              break;
            }
          }
          k = std::max(0, lowest_allocated - 1);
        }
        while (k < dims_.z() && At(i, j, k).tsdf < 0) ++k;
        solid_top[col] = k;
      }
    }
  });
  MarchingCubesGrid grid;
  grid.dims = dims_;
  grid.origin = VoxelCenter(0, 0, 0);
  grid.spacing = options_.voxel_m;
  grid.value = [this](int i, int j, int k) { return At(i, j, k).tsdf; };
  grid.cell_range = [&](int i, int j) {
    int lo = dims_.z(), hi = 0;
    for (int dj = 0; dj < 2; ++dj) {
      for (int di = 0; di < 2; ++di) {
        lo = std::min(lo, solid_top[Column(i + di, j + dj)] - 1);
        hi = std::max(hi, top[Column(i + di, j + dj)] + 1);
      }
    }
    return std::make_pair(std::max(lo, 0), hi);
  };
  return MarchingCubes(grid);
}

std::size_t TsdfVolume::MemoryBytes() const {
  return voxels_.capacity() * sizeof(Voxel) + block_keys_.capacity() * sizeof(Eigen::Vector3i) +
         block_index_.size() * (sizeof(std::uint64_t) + sizeof(int) + 2 * sizeof(void*)) +
         block_index_.bucket_count() * sizeof(void*) +
         (top_occupied_.capacity() + top_allocated_.capacity()) * sizeof(int) +
         observed_.capacity();
}

}  // namespace eogs::fusion
