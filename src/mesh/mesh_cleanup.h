// Mesh repair with CGAL Polygon Mesh Processing (CGAL is PRIVATE to this module): degenerate
// faces, floaters (small connected components), non-manifold vertices, self-intersections, hole
// filling capped by hole size, optional edge-collapse simplification.
#pragma once

#include "mesh/triangle_mesh.h"

#include <string>

namespace eogs::mesh {

struct MeshCleanupOptions {
  // Connected components with fewer faces than this are removed as floaters.
  int min_component_faces = 200;
  // Holes (boundary cycles) with at most this many edges and at most this area (m², area of the
  // cycle's vector area) are filled with triangulate_refine_and_fair_hole; larger ones (e.g. the
  // outer border of a terrain mesh) stay open. 0 disables filling.
  int max_hole_edges = 200;
  double max_hole_area_m2 = 400.0;
  // Fairing of the hole patch (smooth) versus plain triangulation + refinement only.
  bool fair_holes = true;
  // Edge-collapse simplification to this fraction of the edges (1 = off).
  double simplify_edge_ratio = 1.0;

  // Throws ConfigError naming the field.
  void Check() const;
};

struct HoleStats {
  int count = 0;       // boundary cycles
  double area_m2 = 0;  // sum of their vector areas
  int fillable = 0;    // cycles within the size caps
};

struct MeshCleanupReport {
  int input_faces = 0;
  int degenerate_faces_removed = 0;
  int components_before = 0;
  int components_removed = 0;
  int non_manifold_vertices_duplicated = 0;
  bool self_intersecting_before = false;
  bool self_intersecting_after = false;
  HoleStats holes_before;  // after floater removal, before filling
  HoleStats holes_after;
  int holes_filled = 0;
  int hole_fill_failures = 0;
  int output_faces = 0;
  int output_vertices = 0;
  // Wall time per step, seconds: repair (soup, degenerate, non-manifold, components),
  // self-intersections (test and repair), hole filling, simplification and final checks.
  double seconds_repair = 0;
  double seconds_self_intersections = 0;
  double seconds_holes = 0;
  double seconds_final = 0;
};

// Cleans `mesh` in place (vertex colours are dropped when vertices change). Throws ConfigError
// for bad options.
MeshCleanupReport CleanMesh(TriangleMesh& mesh, const MeshCleanupOptions& options = {});

// Checks the test-facing properties with CGAL: every vertex and edge manifold (boundary allowed),
// closed or not, self-intersection.
struct MeshTopology {
  bool is_valid_polygon_mesh = false;
  bool is_manifold = false;  // no non-manifold vertex; every edge has 1 or 2 faces
  bool is_closed = false;
  bool self_intersects = false;
  int num_components = 0;
  int smallest_component_faces = 0;
  int num_boundary_cycles = 0;
};
MeshTopology InspectMesh(const TriangleMesh& mesh);

}  // namespace eogs::mesh
