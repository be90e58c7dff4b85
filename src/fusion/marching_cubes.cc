#include "fusion/marching_cubes.h"

#include "util/check.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace eogs::fusion {
namespace {

// Corner c of a cell is at offset (c & 1, (c >> 1) & 1, (c >> 2) & 1).
Eigen::Vector3i CornerOffset(int c) { return Eigen::Vector3i(c & 1, (c >> 1) & 1, (c >> 2) & 1); }

struct Tables {
  std::array<std::array<int, 2>, 12> edge_corners;  // corners of each edge, lower first
  std::array<int, 12> edge_axis;
  // Triangles per config as edge indices; 100 + l stands for the centroid of loop l of
  // centroid_loops (loops whose every fan would put a diagonal on a cell face, where the neighbour
  // cell could put the same edge: a duplicated edge, i.e. a non-manifold mesh).
  std::array<std::vector<std::array<int, 3>>, 256> triangles;
  std::array<std::vector<std::vector<int>>, 256> centroid_loops;  // loops of those triangles
};

Tables BuildTables() {
  Tables t;
  int edge_of[8][8];
  int e = 0;
  for (int axis = 0; axis < 3; ++axis) {
    for (int c = 0; c < 8; ++c) {
      if (c & (1 << axis)) continue;
      t.edge_corners[e] = {c, c | (1 << axis)};
      t.edge_axis[e] = axis;
      edge_of[c][c | (1 << axis)] = edge_of[c | (1 << axis)][c] = e;
      ++e;
    }
  }
  // Faces, corners counter-clockwise seen from outside the cell.
  const int faces[6][4] = {
      {0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  std::array<int, 12> edge_faces{};  // bit f set: the edge lies on face f
  for (int f = 0; f < 6; ++f) {
    for (int i = 0; i < 4; ++i) edge_faces[edge_of[faces[f][i]][faces[f][(i + 1) % 4]]] |= 1 << f;
  }
  for (int config = 0; config < 256; ++config) {
    auto inside = [config](int c) { return ((config >> c) & 1) != 0; };
    // next[e] = the edge that follows e along the contour. On each face, walking its corners
    // counter-clockwise (seen from outside), a run of inside corners f[i..j] gives the segment
    // from edge (f[i-1], f[i]) to edge (f[j], f[j+1]): the inside corners lie on its right seen
    // from outside, which orients the triangles towards the outside (positive values).
    std::array<int, 12> next;
    next.fill(-1);
    for (const auto& f : faces) {
      for (int i = 0; i < 4; ++i) {
        if (!inside(f[i]) || inside(f[(i + 3) % 4])) continue;  // i starts a run
        int j = i;
        while (inside(f[(j + 1) % 4])) j = (j + 1) % 4;  // stops: f[i - 1] is outside
        next[edge_of[f[(i + 3) % 4]][f[i]]] = edge_of[f[j]][f[(j + 1) % 4]];
      }
    }
    std::array<bool, 12> used{};
    for (int start = 0; start < 12; ++start) {
      if (next[start] < 0 || used[start]) continue;
      std::vector<int> loop;
      for (int cur = start; !used[cur]; cur = next[cur]) {
        used[cur] = true;
        loop.push_back(cur);
        EOGS_CHECK(next[cur] >= 0);
      }
      const int m = static_cast<int>(loop.size());
      // A fan from loop[s] is safe when no diagonal joins two edges of one cell face.
      int fan_start = -1;
      for (int s = 0; s < m && fan_start < 0; ++s) {
        bool safe = true;
        for (int k = 2; k + 1 < m && safe; ++k) {
          safe = (edge_faces[loop[s]] & edge_faces[loop[(s + k) % m]]) == 0;
        }
        if (safe) fan_start = s;
      }
      if (fan_start >= 0) {
        for (int k = 1; k + 1 < m; ++k) {
          t.triangles[config].push_back(
              {loop[fan_start], loop[(fan_start + k) % m], loop[(fan_start + k + 1) % m]});
        }
      } else {
        // Fan around the loop's centroid; 100 + loop number marks which loop.
        const int id = 100 + static_cast<int>(t.centroid_loops[config].size());
        t.centroid_loops[config].push_back(loop);
        for (int k = 0; k < m; ++k) t.triangles[config].push_back({id, loop[k], loop[(k + 1) % m]});
      }
    }
  }
  return t;
}

const Tables& GetTables() {
  static const Tables tables = BuildTables();
  return tables;
}

}  // namespace

mesh::TriangleMesh MarchingCubes(const MarchingCubesGrid& grid) {
  const Tables& tables = GetTables();
  mesh::TriangleMesh out;
  const Eigen::Vector3i& n = grid.dims;
  if (n.minCoeff() < 2) return out;
  // Vertex of grid edge (point p, axis) -> index; key = point index * 3 + axis.
  std::unordered_map<std::uint64_t, int> vertex_of_edge;
  auto point_key = [&n](int i, int j, int k) {
    return (static_cast<std::uint64_t>(k) * n.y() + j) * n.x() + i;
  };
  std::array<float, 8> values;
  for (int j = 0; j + 1 < n.y(); ++j) {
    for (int i = 0; i + 1 < n.x(); ++i) {
      std::pair<int, int> range{0, n.z() - 1};
      if (grid.cell_range) range = grid.cell_range(i, j);
      range.first = std::max(range.first, 0);
      range.second = std::min(range.second, n.z() - 1);
      for (int k = range.first; k < range.second; ++k) {
        int config = 0;
        bool defined = true;
        for (int c = 0; c < 8; ++c) {
          const Eigen::Vector3i o = CornerOffset(c);
          values[c] = grid.value(i + o.x(), j + o.y(), k + o.z());
          if (std::isnan(values[c])) defined = false;
          if (values[c] < 0) config |= 1 << c;
        }
        if (!defined || config == 0 || config == 255) continue;
        int edge_vertex[12];
        std::vector<int> centroid_vertex;
        for (const auto& tri : tables.triangles[config]) {
          for (int e : tri) {
            if (e >= 100) continue;
            const int c0 = tables.edge_corners[e][0], c1 = tables.edge_corners[e][1];
            const Eigen::Vector3i p0 = Eigen::Vector3i(i, j, k) + CornerOffset(c0);
            const std::uint64_t key = point_key(p0.x(), p0.y(), p0.z()) * 3 + tables.edge_axis[e];
            auto [it, inserted] = vertex_of_edge.try_emplace(key, out.num_vertices());
            if (inserted) {
              // Kept off the corners so that no two edge vertices coincide.
              const double s = std::clamp(
                  static_cast<double>(values[c0]) / (values[c0] - values[c1]), 1e-3, 1.0 - 1e-3);
              Eigen::Vector3d pos = p0.cast<double>();
              pos[tables.edge_axis[e]] += s;
              out.vertices.push_back(grid.origin + pos * grid.spacing);
            }
            edge_vertex[e] = it->second;
          }
        }
        for (const auto& tri : tables.triangles[config]) {
          if (tri[0] >= 100) {
            const std::size_t loop_index = static_cast<std::size_t>(tri[0] - 100);
            if (centroid_vertex.size() <= loop_index) {
              Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
              const std::vector<int>& loop = tables.centroid_loops[config][loop_index];
              for (int e : loop) centroid += out.vertices[edge_vertex[e]];
              centroid_vertex.push_back(out.num_vertices());
              out.vertices.push_back(centroid / static_cast<double>(loop.size()));
            }
            out.faces.emplace_back(
                centroid_vertex[loop_index], edge_vertex[tri[1]], edge_vertex[tri[2]]);
            continue;
          }
          out.faces.emplace_back(edge_vertex[tri[0]], edge_vertex[tri[1]], edge_vertex[tri[2]]);
        }
      }
    }
  }
  return out;
}

}  // namespace eogs::fusion
