#include "ricci/geometry/edge_lengths.hpp"

#include <fmt/format.h>

#include "ricci/error.hpp"

namespace ricci {

EdgeData<double> edge_lengths(const SurfaceMesh& mesh, std::span<const Vec3> positions) {
  if (positions.size() < static_cast<std::size_t>(mesh.num_vertices()))
    throw InvalidInput(fmt::format("edge_lengths: {} positions for {} vertices", positions.size(),
                                   mesh.num_vertices()));
  EdgeData<double> l(static_cast<std::size_t>(mesh.num_edges()), 0.0);
  for (Edge e : mesh.edges()) {
    const Halfedge h = SurfaceMesh::halfedge(e);
    l[e] = (positions[mesh.tail(h).idx] - positions[mesh.tip(h).idx]).norm();
  }
  return l;
}

}  // namespace ricci
