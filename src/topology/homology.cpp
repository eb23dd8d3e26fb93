#include "ricci/topology/homology.hpp"

#include <fmt/format.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>
#include <vector>

#include "../mesh/edge_table.hpp"
#include "closed_surface.hpp"
#include "ricci/error.hpp"
#include "ricci/topology/shortest_paths.hpp"

namespace ricci {

HomologyBasis homology_basis(const SurfaceMesh& mesh, const EdgeData<double>& lengths, int root,
                             ShortestPaths* tree) {
  if (lengths.size() != static_cast<std::size_t>(mesh.num_edges()))
    throw InvalidInput(
        fmt::format("homology_basis: {} lengths for {} edges", lengths.size(), mesh.num_edges()));
  topology_detail::require_closed_surface(mesh, "homology_basis");
  if (root < 0)
    for (Vertex v : mesh.vertices())
      if (!mesh.is_isolated(v)) {
        root = v.idx;
        break;
      }
  if (root < 0 || root >= mesh.num_vertices() || mesh.is_isolated(Vertex(root)))
    throw InvalidInput(fmt::format("homology_basis: root {} is not a vertex with faces", root));

  HomologyBasis b;
  b.root = Vertex(root);
  ShortestPaths sp = shortest_paths(mesh, lengths, {b.root});
  std::vector<char> in_tree(static_cast<std::size_t>(mesh.num_edges()), 0);
  for (Vertex v : mesh.vertices())
    if (sp.via[v.idx] >= 0) in_tree[SurfaceMesh::edge(Halfedge(sp.via[v.idx])).idx] = 1;
  auto sigma = [&](Edge e) {
    const Halfedge h = SurfaceMesh::halfedge(e);
    return sp.dist[mesh.tail(h).idx] + lengths[e] + sp.dist[mesh.tip(h).idx];
  };
  // Longest first; lengths equal to 1e-11 of the mean edge length count as ties, broken by edge
  // index, so the basis does not depend on rounding (rigid motions, scalings). The quantized keys
  // are computed once and sorted with their indices (in parallel; the order is total).
  const double quantum = tie_quantum(lengths);
  std::vector<std::pair<long long, int>> keyed;
  for (Edge e : mesh.edges())
    if (!in_tree[e.idx]) keyed.emplace_back(std::llround(sigma(e) / quantum), e.idx);
  tbb::parallel_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& c) {
    return a.first != c.first ? a.first > c.first : a.second < c.second;
  });
  std::vector<int> order(keyed.size());
  for (std::size_t k = 0; k < keyed.size(); ++k) order[k] = keyed[k].second;
  std::vector<std::pair<long long, int>>().swap(keyed);
  detail::UnionFind faces(mesh.num_faces());
  for (int ei : order) {
    const Halfedge h = SurfaceMesh::halfedge(Edge(ei));
    const int f = mesh.face(h).idx, g = mesh.face(SurfaceMesh::twin(h)).idx;
    if (faces.find(f) != faces.find(g)) {
      faces.unite(f, g);  // a cotree edge
      continue;
    }
    b.generators.push_back(Edge(ei));
  }
  b.cut = EdgeData<char>(static_cast<std::size_t>(mesh.num_edges()), 0);
  for (Edge g : b.generators) {
    const Halfedge h = SurfaceMesh::halfedge(g);
    std::vector<Halfedge> loop = path_to(mesh, sp, mesh.tail(h));
    loop.push_back(h);
    const std::vector<Halfedge> back = path_to(mesh, sp, mesh.tip(h));
    for (auto it = back.rbegin(); it != back.rend(); ++it) loop.push_back(SurfaceMesh::twin(*it));
    double len = 0;
    for (Halfedge x : loop) {
      b.cut[SurfaceMesh::edge(x)] = 1;
      len += lengths[SurfaceMesh::edge(x)];
    }
    b.loop_lengths.push_back(len);
    b.loops.push_back(std::move(loop));
  }
  if (tree) *tree = std::move(sp);
  return b;
}

std::vector<int> boundary_word(const SurfaceMesh& mesh, const HomologyBasis& basis) {
  std::vector<int> letter(static_cast<std::size_t>(mesh.num_edges()), 0);
  for (std::size_t i = 0; i < basis.generators.size(); ++i)
    letter[basis.generators[i].idx] = static_cast<int>(i) + 1;
  Halfedge start;
  for (Halfedge h : mesh.halfedges())
    if (basis.cut[SurfaceMesh::edge(h)] && !mesh.is_boundary(h)) {
      start = h;
      break;
    }
  std::vector<int> word;
  if (!start.valid()) return word;
  Halfedge h = start;
  const int limit = 2 * mesh.num_halfedges();
  for (int steps = 0; steps < limit; ++steps) {
    const int l = letter[SurfaceMesh::edge(h).idx];
    if (l) word.push_back(h == SurfaceMesh::halfedge(SurfaceMesh::edge(h)) ? l : -l);
    // The next boundary side: rotate about tip(h) through the faces of the disk until a cut edge.
    Halfedge x = mesh.next(h);
    while (!basis.cut[SurfaceMesh::edge(x)]) x = mesh.next(SurfaceMesh::twin(x));
    h = x;
    if (h == start) break;
  }
  return word;
}

}  // namespace ricci
