#include "ricci/mesh/subdivide.hpp"

#include "edge_table.hpp"

namespace ricci {

TriangleMesh subdivide_midpoint(const TriangleMesh& mesh, int levels) {
  TriangleMesh current = mesh;
  for (int level = 0; level < levels; ++level) {
    const detail::EdgeTable table =
        detail::build_edge_table(current.num_vertices(), current.triangles);
    TriangleMesh next;
    next.positions = current.positions;
    next.positions.reserve(current.positions.size() + table.edges.size());
    for (const auto& e : table.edges)
      next.positions.push_back(0.5 * (current.positions[e[0]] + current.positions[e[1]]));
    const int nv = current.num_vertices();
    next.triangles.reserve(4 * current.triangles.size());
    for (int f = 0; f < current.num_faces(); ++f) {
      if (table.side_edge[3 * f] < 0) continue;
      const Triangle& t = current.triangles[f];
      // m[k]: midpoint of side k, from t[k] to t[k + 1].
      const int m[3] = {nv + table.side_edge[3 * f], nv + table.side_edge[3 * f + 1],
                        nv + table.side_edge[3 * f + 2]};
      next.triangles.push_back({t[0], m[0], m[2]});
      next.triangles.push_back({t[1], m[1], m[0]});
      next.triangles.push_back({t[2], m[2], m[1]});
      next.triangles.push_back({m[0], m[1], m[2]});
    }
    current = std::move(next);
  }
  return current;
}

}  // namespace ricci
