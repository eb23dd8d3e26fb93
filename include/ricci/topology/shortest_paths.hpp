// Shortest paths over the edges of a triangulation under a metric given by edge lengths
// (Dijkstra with a 4-ary heap), from several sources at once.
#pragma once

#include <vector>

#include "ricci/mesh/surface_mesh.hpp"

namespace ricci {

struct ShortestPaths {
  std::vector<double> dist;  // from the nearest source; infinity where unreached
  std::vector<int> via;      // halfedge by which each vertex was reached (-1: source/unreached)
  int reached = -1;          // the stop vertex settled first, or -1
};

// Multi-source Dijkstra over the edges of `mesh` weighted by `lengths`. Stops early once a vertex
// with stop[v] set is settled (stop may be empty). O((V + E) log V).
ShortestPaths shortest_paths(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                             const std::vector<Vertex>& sources,
                             const std::vector<char>& stop = {});

// The quantum to which distances (and sums of lengths) are rounded before they are compared, so
// that ties do not depend on rounding and a rigid motion or a scaling gives the same paths:
// 1e-11 of the mean of the finite positive lengths (1e-11 if there is none). Non-finite lengths,
// which shortest_paths skips, do not enter it.
double tie_quantum(const EdgeData<double>& lengths);

// The halfedges from a source to v along `via`, in order (empty for a source).
std::vector<Halfedge> path_to(const SurfaceMesh& mesh, const ShortestPaths& sp, Vertex v);

}  // namespace ricci
