#include "ricci/geometry/edge_lengths.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <fmt/format.h>

#include "ricci/error.hpp"

namespace ricci {

EdgeData<double> edge_lengths(const SurfaceMesh& mesh, std::span<const Vec3> positions) {
  if (positions.size() < static_cast<std::size_t>(mesh.num_vertices()))
    throw InvalidInput(fmt::format("edge_lengths: {} positions for {} vertices", positions.size(),
                                   mesh.num_vertices()));
  EdgeData<double> l(static_cast<std::size_t>(mesh.num_edges()), 0.0);
  // Each edge on its own: the same lengths for any number of threads.
  tbb::parallel_for(tbb::blocked_range<int>(0, mesh.num_edges(), 16384),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int k = r.begin(); k != r.end(); ++k) {
                        const Halfedge h = SurfaceMesh::halfedge(Edge(k));
                        l[Edge(k)] = (positions[mesh.tail(h).idx] - positions[mesh.tip(h).idx]).norm();
                      }
                    });
  return l;
}

}  // namespace ricci
