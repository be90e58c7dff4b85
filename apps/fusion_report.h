// Prints what a fusion did (views and shifts, volume, timings, mesh cleanup report) on stdout.
#pragma once

#include "dsm/dsm_product.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace eogs::app {

inline void PrintFusion(const dsm::FusionRecord& f) {
  double max_shift = 0;
  for (const dsm::FusionRecord::View& v : f.views) {
    max_shift = std::max({max_shift, std::abs(v.shift.du_px), std::abs(v.shift.dv_px)});
  }
  std::printf(
      "TSDF: %zu training views fused (shift mode %s, largest shift %.2f px), %.3g m voxels, "
      "truncation %.3g m, %dx%dx%d voxels, %ld blocks (%.1f MiB); render %.1f s, integrate %.1f "
      "s\n",
      f.views.size(),
      f.shift_mode.c_str(),
      max_shift,
      f.tsdf.voxel_m,
      f.tsdf.truncation_m(),
      f.volume_voxels[0],
      f.volume_voxels[1],
      f.volume_voxels[2],
      f.num_blocks,
      f.volume_bytes / 1048576.0,
      f.seconds_render,
      f.seconds_integrate);
  if (!f.has_mesh) return;
  const mesh::MeshCleanupReport& c = f.cleanup;
  std::printf(
      "mesh: marching cubes %ld vertices, %ld faces (%.1f s); cleanup %.1f s: %d degenerate "
      "faces removed, %d of %d components removed as floaters (< %d faces), %d non-manifold "
      "vertices duplicated, self-intersections %s -> %s\n"
      "holes: %d (%.1f m2, %d fillable) before, %d filled, %d failed, %d (%.1f m2) after; "
      "%d vertices, %d faces%s\n",
      f.raw_vertices,
      f.raw_faces,
      f.seconds_marching_cubes,
      f.seconds_cleanup,
      c.degenerate_faces_removed,
      c.components_removed,
      c.components_before,
      f.cleanup_options.min_component_faces,
      c.non_manifold_vertices_duplicated,
      c.self_intersecting_before ? "yes" : "no",
      c.self_intersecting_after ? "yes" : "no",
      c.holes_before.count,
      c.holes_before.area_m2,
      c.holes_before.fillable,
      c.holes_filled,
      c.hole_fill_failures,
      c.holes_after.count,
      c.holes_after.area_m2,
      c.output_vertices,
      c.output_faces,
      f.coloured ? ", coloured" : "");
}

}  // namespace eogs::app
