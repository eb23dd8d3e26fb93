#include "ricci/topology/shortest_paths.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace ricci {

namespace {

// A min-heap of (key, vertex) in lexicographic order, four children per node (fewer levels than
// a binary heap, and the four children share a cache line or two). With lazy deletion it pops the
// same sequence as any other min-heap of these pairs: the tree does not depend on it.
class QuadHeap {
 public:
  using Item = std::pair<long long, int>;
  bool empty() const { return items_.empty(); }
  void push(Item x) {
    std::size_t i = items_.size();
    items_.push_back(x);
    while (i > 0) {
      const std::size_t parent = (i - 1) / 4;
      if (!(x < items_[parent])) break;
      items_[i] = items_[parent];
      i = parent;
    }
    items_[i] = x;
  }
  Item pop() {
    const Item top = items_.front();
    const Item last = items_.back();
    items_.pop_back();
    const std::size_t n = items_.size();
    if (n == 0) return top;
    std::size_t i = 0;
    for (;;) {
      const std::size_t first = 4 * i + 1;
      if (first >= n) break;
      std::size_t best = first;
      const std::size_t end = std::min(first + 4, n);
      for (std::size_t c = first + 1; c < end; ++c)
        if (items_[c] < items_[best]) best = c;
      if (!(items_[best] < last)) break;
      items_[i] = items_[best];
      i = best;
    }
    items_[i] = last;
    return top;
  }

 private:
  std::vector<Item> items_;
};

}  // namespace

double tie_quantum(const EdgeData<double>& lengths) {
  double sum = 0;
  std::size_t n = 0;
  for (double l : lengths.raw())
    if (std::isfinite(l) && l > 0) {
      sum += l;
      ++n;
    }
  return n ? 1e-11 * (sum / static_cast<double>(n)) : 1e-11;
}

ShortestPaths shortest_paths(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                             const std::vector<Vertex>& sources, const std::vector<char>& stop) {
  const auto nv = static_cast<std::size_t>(mesh.num_vertices());
  ShortestPaths sp;
  sp.dist.assign(nv, std::numeric_limits<double>::infinity());
  sp.via.assign(nv, -1);
  // Distances are compared after rounding to 1e-11 of the mean edge length, with ties broken by
  // vertex index, so that the tree does not depend on rounding: a rigid motion or a scaling of
  // the input gives the same paths. Each vertex keeps its distance's rounded key.
  const double quantum = tie_quantum(lengths);
  auto key = [&](double d) { return std::llround(d / quantum); };
  constexpr long long unreached = std::numeric_limits<long long>::max();
  std::vector<long long> best(nv, unreached);  // key of dist, unreached while infinite
  QuadHeap heap;
  for (Vertex v : sources) {
    sp.dist[v.idx] = 0;
    best[static_cast<std::size_t>(v.idx)] = 0;
    heap.push({0, v.idx});
  }
  std::vector<char> settled(nv, 0);
  while (!heap.empty()) {
    const int v = heap.pop().second;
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
      if (!std::isfinite(nd)) return;  // an infinite (or NaN) length reaches nothing
      const long long k = key(nd);
      if (k < best[static_cast<std::size_t>(w)] || best[static_cast<std::size_t>(w)] == unreached) {
        sp.dist[w] = nd;
        sp.via[w] = h.idx;
        best[static_cast<std::size_t>(w)] = k;
        heap.push({k, w});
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
