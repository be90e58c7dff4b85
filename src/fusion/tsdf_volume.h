// Sparse TSDF volume of METHOD §8.2–8.5 in the metric scene frame (metres, relative to the scene
// centre c: X = world × s). Voxel (i, j, k) has its centre at min_m + (i + 0.5, j + 0.5, k +
// 0.5)·voxel. Storage: 8³-voxel blocks in a hash map, allocated only where some view's viewing ray
// passes within the truncation band (plus one voxel) of its observed surface; every other voxel is
// "untouched" (T = 1, W = 0). The bottom-up fill of the priors is kept per column (the highest
// occupied voxel) instead of being allocated, so memory scales with the observed surface, not
// with the box.
#pragma once

#include "fusion/range_image.h"
#include "mesh/triangle_mesh.h"

#include <Eigen/Core>

#include <cstdint>
#include <unordered_map>
#include <vector>

namespace eogs::fusion {

struct TsdfOptions {
  double voxel_m = 0.5;            // METHOD §8.2 vox_size
  double truncation_factor = 4.0;  // μ = truncation_factor × voxel_m (2 m)
  bool apply_priors = true;        // METHOD §8.5 (floor, isolated voxels, bottom-up fill)
  // Not in the reference (0 = off, the reference behaviour): an observation whose four bilinear
  // altitude taps span more than this (metres) straddles an occlusion edge of the altitude map
  // and is dropped instead of being integrated as a blend of both sides.
  double max_altitude_jump_m = 0.0;

  double truncation_m() const { return truncation_factor * voxel_m; }
  // Throws ConfigError naming the field.
  void Check() const;
};

// Axis-aligned volume bounds in the metric frame.
struct VolumeBounds {
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_m = Eigen::Vector3d::Zero();
};

// METHOD §8.2 bounds [min_world, max_world]·s, with the horizontal minimum moved down onto the
// UTM lattice of multiples of voxel_m (E0 + min_x ≡ 0 mod voxel), so that voxel columns coincide
// with the cells of a DSM grid of the same cell size (cell edges at multiples of the cell size).
VolumeBounds SceneVolumeBounds(const Eigen::Vector3d& min_world,
                               const Eigen::Vector3d& max_world,
                               double scale_m,
                               const Eigen::Vector3d& center_utm,
                               double voxel_m);

// The fused surface of one voxel column.
struct ColumnSurface {
  bool observed = false;  // some voxel of the column got a positive integrated weight
  double z_m = 0;         // highest zero crossing (metric frame, i.e. ellipsoidal height), metres
  float weight = 0;       // integrated weight of the occupied voxel at that crossing
};

class TsdfVolume {
 public:
  static constexpr int kBlockSize = 8;
  static constexpr int kBlockVoxels = kBlockSize * kBlockSize * kBlockSize;

  struct Voxel {
    float tsdf = 1.0f;    // truncated signed distance / μ, in [-1, 1], positive above
    float weight = 0.0f;  // sum of cosine weights (priors set 1)
  };

  // Throws ConfigError for bad options or empty bounds.
  TsdfVolume(const TsdfOptions& options, const VolumeBounds& bounds, double scale_m);

  // Allocates the blocks within the band of every view's surface, then integrates every view
  // into every allocated voxel (METHOD §8.4), in parallel over blocks. Call once.
  void Integrate(const std::vector<AltitudeView>& views);
  // METHOD §8.5 on the integrated volume; masks are taken before any edit. Integrate() calls it
  // when options.apply_priors.
  void ApplyPriors();

  // Voxel value, including the implicit parts (untouched, floor, bottom-up fill).
  Voxel At(int i, int j, int k) const;
  ColumnSurface Surface(int i, int j) const;
  // Marching cubes at level 0 over the columns that can hold the surface; metric frame, faces
  // oriented outwards (towards positive TSDF).
  mesh::TriangleMesh ExtractMesh() const;

  Eigen::Vector3i dims() const { return dims_; }  // voxels per axis
  const Eigen::Vector3d& origin_m() const { return bounds_.min_m; }
  double voxel_m() const { return options_.voxel_m; }
  Eigen::Vector3d VoxelCenter(int i, int j, int k) const {
    return bounds_.min_m + (Eigen::Vector3d(i, j, k).array() + 0.5).matrix() * options_.voxel_m;
  }
  std::size_t num_blocks() const { return block_keys_.size(); }
  // Bytes held by the voxel blocks, the hash map and the per-column arrays.
  std::size_t MemoryBytes() const;
  bool priors_applied() const { return priors_applied_; }

  // For tests: allocates the block holding voxel (i, j, k) and sets it (no integration).
  void SetVoxelForTest(int i, int j, int k, Voxel value);
  // Recomputes the per-column summaries after SetVoxelForTest.
  void FinishIntegrationForTest() { SummarizeColumns(); }

 private:
  std::uint64_t BlockKey(int bx, int by, int bz) const {
    return (static_cast<std::uint64_t>(bz) * block_dims_.y() + by) * block_dims_.x() + bx;
  }
  int FindBlock(int bx, int by, int bz) const;
  int AllocateBlock(int bx, int by, int bz);
  const Voxel* StoredVoxel(int i, int j, int k) const;
  void SummarizeColumns();
  std::size_t Column(int i, int j) const { return static_cast<std::size_t>(j) * dims_.x() + i; }

  TsdfOptions options_;
  VolumeBounds bounds_;
  double scale_m_;
  Eigen::Vector3i dims_;
  Eigen::Vector3i block_dims_;
  std::unordered_map<std::uint64_t, int> block_index_;
  std::vector<Eigen::Vector3i> block_keys_;  // [B] block coordinates
  std::vector<Voxel> voxels_;                // [B, 8, 8, 8] z-major inside a block: (z, y, x)
  // Per voxel column, from the integrated volume before the priors' edits:
  std::vector<int> top_occupied_;       // highest k with T ≤ 0, -1 if none
  std::vector<int> top_allocated_;      // highest allocated k, -1 if none
  std::vector<std::uint8_t> observed_;  // some voxel has W > 0
  bool priors_applied_ = false;
};

}  // namespace eogs::fusion
