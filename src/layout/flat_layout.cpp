#include "ricci/layout/flat_layout.hpp"

#include <fmt/format.h>

#include <cmath>

#include "ricci/error.hpp"
#include "ricci/geometry/triangle.hpp"

namespace ricci {

FlatLayout layout_flat(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                       const EdgeData<char>& cut) {
  const int nf = mesh.num_faces();
  if (static_cast<int>(lengths.size()) != mesh.num_edges())
    throw InvalidInput(
        fmt::format("layout_flat: {} lengths for {} edges", lengths.size(), mesh.num_edges()));
  const bool has_cut = cut.size() != 0;
  FlatLayout out;
  out.corner = CornerData<Vec2>(static_cast<std::size_t>(mesh.num_corners()), Vec2::Zero());
  out.vertex = VertexData<Vec2>(static_cast<std::size_t>(mesh.num_vertices()), Vec2::Zero());
  std::vector<char> placed_face(static_cast<std::size_t>(nf), 0);
  std::vector<char> placed_vertex(static_cast<std::size_t>(mesh.num_vertices()), 0);
  auto length = [&](Halfedge h) { return lengths[SurfaceMesh::edge(h)]; };
  auto record = [&](Halfedge h, const Vec2& p) {
    out.corner[mesh.corner(h)] = p;
    const Vertex v = mesh.tail(h);
    if (!placed_vertex[v.idx]) {
      placed_vertex[v.idx] = 1;
      out.vertex[v] = p;
    }
  };
  // The third corner of the face of h, given positions a (tail of h) and b (tip of h), on the
  // left of a -> b.
  auto apex = [&](Halfedge h, const Vec2& a, const Vec2& b) {
    const Halfedge hn = mesh.next(h), hp = mesh.next(hn);
    const Lengths3 l = {length(h), length(hn), length(hp)};  // opposite apex, a, b
    if (!is_valid_triangle(Geometry::euclidean, l))
      throw InvalidInput(
          fmt::format("layout_flat: face {} violates the triangle inequality", mesh.face(h).idx));
    const Angles3 t = triangle_angles(Geometry::euclidean, l);  // t[1] at a
    const Vec2 d = (b - a) / l[0];
    const Vec2 n(-d.y(), d.x());
    return Vec2(a + length(hp) * (std::cos(t[1]) * d + std::sin(t[1]) * n));
  };

  std::vector<int> queue;
  for (int root = 0; root < nf; ++root) {
    if (placed_face[root]) continue;
    ++out.components;
    const Halfedge h0 = mesh.halfedge(Face(root));
    const Vec2 a(0, 0), b(length(h0), 0);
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
        const Vec2 pa = out.corner[mesh.corner(h)];
        const Vec2 pb = out.corner[mesh.corner(mesh.next(h))];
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
  return out;
}

}  // namespace ricci
