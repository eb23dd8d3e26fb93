#include "ricci/topology/fundamental_domain.hpp"

#include <fmt/format.h>

#include <cstdlib>

#include "ricci/error.hpp"

namespace ricci {

namespace {

// The next halfedge leaving tail(x), counterclockwise (closed surface: every halfedge has a face).
Halfedge ccw(const SurfaceMesh& mesh, Halfedge x) { return SurfaceMesh::twin(mesh.prev(x)); }

}  // namespace

FundamentalDomain slice_along(const SurfaceMesh& mesh, const EdgeData<char>& cut) {
  if (cut.size() != static_cast<std::size_t>(mesh.num_edges()))
    throw InvalidInput(
        fmt::format("slice_along: cut has {} entries for {} edges", cut.size(), mesh.num_edges()));
  if (mesh.num_boundary_loops() != 0)
    throw TopologyError(fmt::format("slice_along: needs a closed surface, got {} boundary loops",
                                    mesh.num_boundary_loops()));
  FundamentalDomain d;
  // copy[x]: the disk vertex at tail(x) in face(x).
  std::vector<int> copy(static_cast<std::size_t>(mesh.num_halfedges()), -1);
  for (Vertex v : mesh.vertices()) {
    if (mesh.is_isolated(v)) continue;
    // Start the counterclockwise sweep at a cut edge when there is one: every cut edge crossed
    // begins a new wedge, hence a new copy of v.
    Halfedge start = mesh.halfedge(v), x = start;
    do {
      if (cut[SurfaceMesh::edge(x)]) {
        start = x;
        break;
      }
      x = ccw(mesh, x);
    } while (x != mesh.halfedge(v));
    x = start;
    int current = -1;
    do {
      if (current < 0 || cut[SurfaceMesh::edge(x)]) {
        current = static_cast<int>(d.original_vertex.size());
        d.original_vertex.push_back(v.idx);
      }
      copy[x.idx] = current;
      x = ccw(mesh, x);
    } while (x != start);
  }
  std::vector<Triangle> faces;
  faces.reserve(static_cast<std::size_t>(mesh.num_faces()));
  for (Face f : mesh.faces()) {
    const Halfedge h0 = mesh.halfedge(f);
    const Halfedge h1 = mesh.next(h0), h2 = mesh.next(h1);
    faces.push_back({copy[h0.idx], copy[h1.idx], copy[h2.idx]});
  }
  d.disk = SurfaceMesh(static_cast<int>(d.original_vertex.size()), faces);
  for (const BoundaryLoop& loop : d.disk.boundary_loops())
    for (Halfedge h : loop.halfedges) d.boundary.push_back(h);
  // The surface edge of each side: the halfedge of the same face between the original vertices.
  std::vector<int> first_side(static_cast<std::size_t>(mesh.num_edges()), -1);
  d.partner.assign(d.boundary.size(), -1);
  for (std::size_t k = 0; k < d.boundary.size(); ++k) {
    const Halfedge h = d.boundary[k];
    const Face f = d.disk.face(h);
    const int a = d.original_vertex[static_cast<std::size_t>(d.disk.tail(h).idx)];
    Halfedge g = mesh.halfedge(f);
    while (mesh.tail(g).idx != a) g = mesh.next(g);
    const Edge e = SurfaceMesh::edge(g);
    d.original_edge.push_back(e);
    int& first = first_side[e.idx];
    if (first < 0) {
      first = static_cast<int>(k);
    } else {
      d.partner[k] = first;
      d.partner[static_cast<std::size_t>(first)] = static_cast<int>(k);
    }
  }
  return d;
}

std::vector<Halfedge> word_path(const HomologyBasis& basis, const Word& word) {
  std::vector<Halfedge> path;
  for (int l : word) {
    const std::size_t i = static_cast<std::size_t>(std::abs(l) - 1);
    if (l == 0 || i >= basis.loops.size())
      throw InvalidInput(fmt::format("word_path: letter {} for {} loops", l, basis.loops.size()));
    const std::vector<Halfedge>& loop = basis.loops[i];
    if (l > 0) {
      path.insert(path.end(), loop.begin(), loop.end());
    } else {
      for (auto it = loop.rbegin(); it != loop.rend(); ++it) path.push_back(SurfaceMesh::twin(*it));
    }
  }
  return path;
}

int intersection_number(const SurfaceMesh& mesh, const std::vector<Halfedge>& alpha,
                        const std::vector<Halfedge>& beta) {
  for (const auto* p : {&alpha, &beta}) {
    if (p->empty()) throw InvalidInput("intersection_number: empty path");
    for (std::size_t i = 0; i < p->size(); ++i) {
      const Halfedge a = (*p)[i], b = (*p)[(i + 1) % p->size()];
      if (mesh.tip(a) != mesh.tail(b))
        throw InvalidInput(fmt::format(
            "intersection_number: the path is not closed: halfedge {} ends at vertex {}, the next "
            "one ({}) starts at vertex {}",
            a.idx, mesh.tip(a).idx, b.idx, mesh.tail(b).idx));
    }
  }
  // c(x) for the halfedges leaving the vertices of alpha, swept left to right by alpha'.
  std::vector<int> c(static_cast<std::size_t>(mesh.num_halfedges()), 0);
  for (std::size_t i = 0; i < alpha.size(); ++i) {
    const Halfedge in = alpha[i], out = alpha[(i + 1) % alpha.size()];
    const Halfedge stop = SurfaceMesh::twin(in);
    for (Halfedge x = ccw(mesh, out); x != stop && x != out; x = ccw(mesh, x)) {
      ++c[static_cast<std::size_t>(x.idx)];
      --c[static_cast<std::size_t>(SurfaceMesh::twin(x).idx)];
    }
  }
  int sum = 0;
  for (Halfedge x : beta) sum += c[static_cast<std::size_t>(x.idx)];
  return sum;
}

}  // namespace ricci
