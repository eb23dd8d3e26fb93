// Internal: the traversal the layouts share. A metric is developed triangle by triangle across the
// edges of a breadth-first spanning tree of the dual graph, so the chain of developed triangles
// from the root to any face - along which rounding accumulates - is as short as the dual graph
// allows. The layouts differ only in where their points live (the plane, the sphere), how the
// first triangle is placed and how a triangle's third vertex follows from a developed edge.
#pragma once

#include <algorithm>
#include <type_traits>
#include <utility>
#include <vector>

#include "ricci/mesh/surface_mesh.hpp"

namespace ricci::layout_detail {

// Fills out.corner (position of corner 3f + k), out.vertex (of each vertex's corner reached
// first; zero without faces), out.max_mismatch (largest |p - q| of two corners of one vertex
// joined across a crossed edge) and out.components of a layout struct.
//   start(h) -> std::pair<Point, Point>: where tail(h) and tip(h) go, h the first halfedge of a
//     component's first face (components are developed in face order);
//   apex(h, a, b) -> Point: the third corner of h's face, with tail(h) at a and tip(h) at b.
// Edges marked in `cut` (empty: none) are not crossed. When `first` is valid, its face is the
// root of the first component and start() receives it. O(F) calls.
template <class Layout, class Start, class Apex>
void develop(const SurfaceMesh& mesh, const EdgeData<char>& cut, Start&& start, Apex&& apex,
             Layout& out, Halfedge first = Halfedge()) {
  using Point = std::decay_t<decltype(out.vertex.raw()[0])>;
  const int nf = mesh.num_faces();
  const bool has_cut = cut.size() != 0;
  out.corner =
      CornerData<Point>(static_cast<std::size_t>(mesh.num_corners()), Point(Point::Zero()));
  out.vertex =
      VertexData<Point>(static_cast<std::size_t>(mesh.num_vertices()), Point(Point::Zero()));
  out.max_mismatch = 0;
  out.components = 0;
  std::vector<char> placed_face(static_cast<std::size_t>(nf), 0);
  std::vector<char> placed_vertex(static_cast<std::size_t>(mesh.num_vertices()), 0);
  auto record = [&](Halfedge h, const Point& p) {
    out.corner[mesh.corner(h)] = p;
    const Vertex v = mesh.tail(h);
    if (!placed_vertex[v.idx]) {
      placed_vertex[v.idx] = 1;
      out.vertex[v] = p;
    }
  };
  std::vector<int> queue;
  for (int r = first.valid() ? -1 : 0; r < nf; ++r) {
    const int root = r < 0 ? mesh.face(first).idx : r;
    if (placed_face[root]) continue;
    ++out.components;
    const Halfedge h0 = r < 0 ? first : mesh.halfedge(Face(root));
    const auto [a, b] = start(h0);
    record(h0, a);
    record(mesh.next(h0), b);
    record(mesh.next(mesh.next(h0)), apex(h0, a, b));
    placed_face[root] = 1;
    queue.assign(1, root);
    for (std::size_t q = 0; q < queue.size(); ++q) {
      Halfedge h = mesh.halfedge(Face(queue[q]));
      for (int k = 0; k < 3; ++k, h = mesh.next(h)) {
        const Halfedge t = SurfaceMesh::twin(h);
        if (mesh.is_boundary(t) || (has_cut && cut[SurfaceMesh::edge(h)])) continue;
        const Face g = mesh.face(t);
        // h runs a -> b in this face; its twin runs b -> a in g, and g lies on the other side.
        const Point pa = out.corner[mesh.corner(h)];
        const Point pb = out.corner[mesh.corner(mesh.next(h))];
        if (placed_face[g.idx]) {
          out.max_mismatch = std::max({out.max_mismatch, (out.corner[mesh.corner(t)] - pb).norm(),
                                       (out.corner[mesh.corner(mesh.next(t))] - pa).norm()});
          continue;
        }
        record(t, pb);
        record(mesh.next(t), pa);
        record(mesh.next(mesh.next(t)), apex(t, pb, pa));
        placed_face[g.idx] = 1;
        queue.push_back(g.idx);
      }
    }
  }
}

}  // namespace ricci::layout_detail
