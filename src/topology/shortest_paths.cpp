#include "ricci/topology/shortest_paths.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace ricci {

ShortestPaths shortest_paths(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                             const std::vector<Vertex>& sources, const std::vector<char>& stop) {
  ShortestPaths sp;
  sp.dist.assign(static_cast<std::size_t>(mesh.num_vertices()),
                 std::numeric_limits<double>::infinity());
  sp.via.assign(static_cast<std::size_t>(mesh.num_vertices()), -1);
  // Distances are compared after rounding to 1e-11 of the mean edge length, with ties broken by
  // vertex index, so that the tree does not depend on rounding: a rigid motion or a scaling of
  // the input gives the same paths.
  double mean = 0;
  for (double l : lengths.raw()) mean += l;
  mean = lengths.size() ? mean / static_cast<double>(lengths.size()) : 1.0;
  const double quantum = mean > 0 ? 1e-11 * mean : 1e-11;
  auto key = [&](double d) { return std::llround(d / quantum); };
  using Item = std::pair<long long, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  for (Vertex v : sources) {
    sp.dist[v.idx] = 0;
    heap.emplace(0, v.idx);
  }
  std::vector<char> settled(static_cast<std::size_t>(mesh.num_vertices()), 0);
  while (!heap.empty()) {
    const int v = heap.top().second;
    heap.pop();
    if (settled[v]) continue;
    settled[v] = 1;
    if (!stop.empty() && stop[v]) {
      sp.reached = v;
      break;
    }
    const double d = sp.dist[v];
    mesh.for_each_outgoing(Vertex(v), [&](Halfedge h) {
      const int w = mesh.tip(h).idx;
      if (settled[w]) return;
      const double nd = d + lengths[SurfaceMesh::edge(h)];
      if (!std::isfinite(sp.dist[w]) || key(nd) < key(sp.dist[w])) {
        sp.dist[w] = nd;
        sp.via[w] = h.idx;
        heap.emplace(key(nd), w);
      }
    });
  }
  return sp;
}

std::vector<Halfedge> path_to(const SurfaceMesh& mesh, const ShortestPaths& sp, Vertex v) {
  std::vector<Halfedge> path;
  for (int x = v.idx; sp.via[x] >= 0; x = mesh.tail(Halfedge(sp.via[x])).idx)
    path.push_back(Halfedge(sp.via[x]));
  std::reverse(path.begin(), path.end());
  return path;
}

}  // namespace ricci
