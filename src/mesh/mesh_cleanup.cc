#include "mesh/mesh_cleanup.h"

#include "util/check.h"
#include "util/error.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/repair_self_intersections.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_ratio_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <limits>
#include <map>
#include <sstream>
#include <vector>

namespace eogs::mesh {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
using Halfedge = SurfaceMesh::Halfedge_index;
using Face = SurfaceMesh::Face_index;

// The mesh is shifted to its first vertex before it reaches CGAL: UTM coordinates (~10⁶ m) would
// waste half of the double mantissa in the predicates' filters.
Eigen::Vector3d LocalOrigin(const TriangleMesh& mesh) {
  return mesh.vertices.empty() ? Eigen::Vector3d::Zero() : mesh.vertices.front();
}

SurfaceMesh ToSurfaceMesh(const TriangleMesh& mesh, const Eigen::Vector3d& origin) {
  std::vector<Point> points;
  points.reserve(mesh.vertices.size());
  for (const Eigen::Vector3d& v : mesh.vertices) {
    const Eigen::Vector3d p = v - origin;
    points.emplace_back(p.x(), p.y(), p.z());
  }
  std::vector<std::array<std::size_t, 3>> polygons;
  polygons.reserve(mesh.faces.size());
  for (const Eigen::Vector3i& f : mesh.faces) {
    polygons.push_back({static_cast<std::size_t>(f[0]),
                        static_cast<std::size_t>(f[1]),
                        static_cast<std::size_t>(f[2])});
  }
  // Merges duplicate points and removes polygons with repeated vertices (combinatorially
  // degenerate) and duplicate polygons.
  PMP::repair_polygon_soup(points, polygons);
  // Orients consistently; duplicates points where the soup is not manifold.
  PMP::orient_polygon_soup(points, polygons);
  SurfaceMesh sm;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, sm);
  return sm;
}

TriangleMesh FromSurfaceMesh(const SurfaceMesh& sm, const Eigen::Vector3d& origin) {
  TriangleMesh out;
  std::map<SurfaceMesh::Vertex_index, int> index;
  for (SurfaceMesh::Vertex_index v : sm.vertices()) {
    const Point& p = sm.point(v);
    index[v] = static_cast<int>(out.vertices.size());
    out.vertices.push_back(Eigen::Vector3d(p.x(), p.y(), p.z()) + origin);
  }
  for (Face f : sm.faces()) {
    Eigen::Vector3i tri;
    int k = 0;
    for (SurfaceMesh::Vertex_index v : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      if (k < 3) tri[k] = index[v];
      ++k;
    }
    EOGS_CHECK(k == 3);
    out.faces.push_back(tri);
  }
  return out;
}

// Vector area of a boundary cycle (|½ Σ p_i × p_{i+1}|), and its edge count.
std::pair<double, int> CycleSize(const SurfaceMesh& sm, Halfedge h) {
  Eigen::Vector3d vector_area = Eigen::Vector3d::Zero();
  int edges = 0;
  for (Halfedge e : CGAL::halfedges_around_face(h, sm)) {
    const Point& a = sm.point(sm.source(e));
    const Point& b = sm.point(sm.target(e));
    vector_area +=
        0.5 * Eigen::Vector3d(a.x(), a.y(), a.z()).cross(Eigen::Vector3d(b.x(), b.y(), b.z()));
    ++edges;
  }
  return {vector_area.norm(), edges};
}

std::vector<Halfedge> BoundaryCycles(SurfaceMesh& sm) {
  std::vector<Halfedge> cycles;
  PMP::extract_boundary_cycles(sm, std::back_inserter(cycles));
  return cycles;
}

HoleStats MeasureHoles(SurfaceMesh& sm, const MeshCleanupOptions& options) {
  HoleStats stats;
  for (Halfedge h : BoundaryCycles(sm)) {
    const auto [area, edges] = CycleSize(sm, h);
    ++stats.count;
    stats.area_m2 += area;
    if (edges <= options.max_hole_edges && area <= options.max_hole_area_m2) ++stats.fillable;
  }
  return stats;
}

std::vector<int> ComponentSizes(SurfaceMesh& sm) {
  auto fcc = sm.add_property_map<Face, std::size_t>("f:cc_inspect", 0).first;
  const std::size_t n = PMP::connected_components(sm, fcc);
  std::vector<int> sizes(n, 0);
  for (Face f : sm.faces()) ++sizes[fcc[f]];
  sm.remove_property_map(fcc);
  return sizes;
}

}  // namespace

void MeshCleanupOptions::Check() const {
  auto fail = [](const std::string& field, double value, const std::string& expected) {
    std::ostringstream msg;
    msg << "mesh cleanup: invalid option; expected " << expected << " (" << field << "=" << value
        << ")";
    throw ConfigError(msg.str());
  };
  if (min_component_faces < 0) fail("min_component_faces", min_component_faces, ">= 0");
  if (max_hole_edges < 0) fail("max_hole_edges", max_hole_edges, ">= 0");
  if (!(max_hole_area_m2 >= 0)) fail("max_hole_area_m2", max_hole_area_m2, ">= 0");
  if (!(simplify_edge_ratio > 0 && simplify_edge_ratio <= 1)) {
    fail("simplify_edge_ratio", simplify_edge_ratio, "a fraction in (0, 1]");
  }
}

MeshCleanupReport CleanMesh(TriangleMesh& mesh, const MeshCleanupOptions& options) {
  options.Check();
  auto lap = [last = std::chrono::steady_clock::now()]() mutable {
    const auto now = std::chrono::steady_clock::now();
    const double seconds = std::chrono::duration<double>(now - last).count();
    last = now;
    return seconds;
  };
  MeshCleanupReport report;
  report.input_faces = mesh.num_faces();
  const Eigen::Vector3d origin = LocalOrigin(mesh);
  SurfaceMesh sm = ToSurfaceMesh(mesh, origin);

  // Geometrically degenerate faces (collinear vertices, zero-length edges).
  PMP::remove_degenerate_faces(sm);
  sm.collect_garbage();
  // Faces lost between the input and here: repeated-vertex and duplicate faces dropped by the
  // soup repair and conversion, then the geometrically degenerate ones.
  report.degenerate_faces_removed = report.input_faces - static_cast<int>(sm.number_of_faces());

  report.non_manifold_vertices_duplicated =
      static_cast<int>(PMP::duplicate_non_manifold_vertices(sm));

  report.components_before = static_cast<int>(ComponentSizes(sm).size());
  if (options.min_component_faces > 0) {
    report.components_removed = static_cast<int>(PMP::keep_large_connected_components(
        sm, static_cast<std::size_t>(options.min_component_faces)));
    sm.collect_garbage();
  }

  report.seconds_repair = lap();
  report.self_intersecting_before = PMP::does_self_intersect(sm);
  if (report.self_intersecting_before) {
    PMP::experimental::remove_self_intersections(sm);
    sm.collect_garbage();
  }

  report.seconds_self_intersections = lap();
  report.holes_before = MeasureHoles(sm, options);
  if (options.max_hole_edges > 0) {
    for (Halfedge h : BoundaryCycles(sm)) {
      const auto [area, edges] = CycleSize(sm, h);
      if (edges > options.max_hole_edges || area > options.max_hole_area_m2) continue;
      std::vector<Face> patch_faces;
      std::vector<SurfaceMesh::Vertex_index> patch_vertices;
      bool ok = false;
      if (options.fair_holes) {
        ok = std::get<0>(PMP::triangulate_refine_and_fair_hole(
            sm, h, std::back_inserter(patch_faces), std::back_inserter(patch_vertices)));
      } else {
        PMP::triangulate_and_refine_hole(
            sm, h, std::back_inserter(patch_faces), std::back_inserter(patch_vertices));
        ok = !patch_faces.empty();
      }
      ok ? ++report.holes_filled : ++report.hole_fill_failures;
    }
  }

  report.seconds_holes = lap();
  if (options.simplify_edge_ratio < 1.0) {
    namespace SMS = CGAL::Surface_mesh_simplification;
    SMS::edge_collapse(sm,
                       SMS::Count_ratio_stop_predicate<SurfaceMesh>(options.simplify_edge_ratio));
    sm.collect_garbage();
  }
  report.self_intersecting_after = PMP::does_self_intersect(sm);
  report.holes_after = MeasureHoles(sm, options);

  mesh = FromSurfaceMesh(sm, origin);
  report.seconds_final = lap();
  report.output_faces = mesh.num_faces();
  report.output_vertices = mesh.num_vertices();
  return report;
}

MeshTopology InspectMesh(const TriangleMesh& mesh) {
  MeshTopology topo;
  const Eigen::Vector3d origin = LocalOrigin(mesh);
  // Built directly (no soup repair) so that defects of `mesh` stay visible.
  SurfaceMesh sm;
  std::vector<SurfaceMesh::Vertex_index> vertex;
  for (const Eigen::Vector3d& v : mesh.vertices) {
    const Eigen::Vector3d p = v - origin;
    vertex.push_back(sm.add_vertex(Point(p.x(), p.y(), p.z())));
  }
  bool all_faces_added = true;
  for (const Eigen::Vector3i& f : mesh.faces) {
    // add_face refuses a face that would make an edge non-manifold or flip orientation.
    if (sm.add_face(vertex[f[0]], vertex[f[1]], vertex[f[2]]) == SurfaceMesh::null_face()) {
      all_faces_added = false;
    }
  }
  topo.is_valid_polygon_mesh = all_faces_added && sm.is_valid(false);
  // A vertex is manifold when its one umbrella (circulation around it) meets every halfedge
  // that points to it (PMP::is_non_manifold_vertex does the same test at O(V) per call).
  std::vector<int> incoming(sm.number_of_vertices(), 0);
  for (Halfedge h : sm.halfedges()) ++incoming[sm.target(h)];
  bool non_manifold_vertex = false;
  for (SurfaceMesh::Vertex_index v : sm.vertices()) {
    if (sm.is_isolated(v)) continue;
    int umbrella = 0;
    for (Halfedge h : CGAL::halfedges_around_target(sm.halfedge(v), sm)) {
      (void)h;
      ++umbrella;
    }
    if (umbrella != incoming[v]) non_manifold_vertex = true;
  }
  topo.is_manifold = topo.is_valid_polygon_mesh && !non_manifold_vertex;
  topo.is_closed = CGAL::is_closed(sm);
  topo.self_intersects = PMP::does_self_intersect(sm);
  const std::vector<int> sizes = ComponentSizes(sm);
  topo.num_components = static_cast<int>(sizes.size());
  topo.smallest_component_faces = sizes.empty() ? 0 : *std::min_element(sizes.begin(), sizes.end());
  topo.num_boundary_cycles = static_cast<int>(BoundaryCycles(sm).size());
  return topo;
}

}  // namespace eogs::mesh
