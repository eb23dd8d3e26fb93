#include "ricci/topology/shortest_paths.hpp"

#include <algorithm>
#include <limits>
#include <queue>

namespace ricci {

ShortestPaths shortest_paths(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                             const std::vector<Vertex>& sources, const std::vector<char>& stop) {
  ShortestPaths sp;
  sp.dist.assign(static_cast<std::size_t>(mesh.num_vertices()),
                 std::numeric_limits<double>::infinity());
  sp.via.assign(static_cast<std::size_t>(mesh.num_vertices()), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  for (Vertex v : sources) {
    sp.dist[v.idx] = 0;
    heap.emplace(0.0, v.idx);
  }
  while (!heap.empty()) {
    const auto [d, v] = heap.top();
    heap.pop();
    if (d > sp.dist[v]) continue;
    if (!stop.empty() && stop[v]) {
      sp.reached = v;
      break;
    }
    mesh.for_each_outgoing(Vertex(v), [&](Halfedge h) {
      const int w = mesh.tip(h).idx;
      const double nd = d + lengths[SurfaceMesh::edge(h)];
      if (nd < sp.dist[w]) {
        sp.dist[w] = nd;
        sp.via[w] = h.idx;
        heap.emplace(nd, w);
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
