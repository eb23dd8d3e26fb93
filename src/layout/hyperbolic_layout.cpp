#include "ricci/layout/hyperbolic_layout.hpp"

#include <fmt/format.h>

#include <cmath>

#include "ricci/error.hpp"
#include "ricci/geometry/triangle.hpp"
#include "develop.hpp"

namespace ricci {
namespace {

using Complex = std::complex<double>;

Complex to_complex(const Vec2& p) { return {p.x(), p.y()}; }

// Breadth-first distances over the faces, across uncut edges, and the parent of each face.
std::vector<int> bfs(const SurfaceMesh& mesh, const EdgeData<char>& cut, int root,
                     std::vector<int>& parent) {
  std::vector<int> depth(static_cast<std::size_t>(mesh.num_faces()), -1), queue{root};
  parent.assign(static_cast<std::size_t>(mesh.num_faces()), -1);
  depth[root] = 0;
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const Halfedge h0 = mesh.halfedge(Face(queue[q]));
    for (Halfedge h : {h0, mesh.next(h0), mesh.next(mesh.next(h0))}) {
      const Halfedge t = SurfaceMesh::twin(h);
      if (mesh.is_boundary(t) || (cut.size() != 0 && cut[SurfaceMesh::edge(h)])) continue;
      const int g = mesh.face(t).idx;
      if (depth[g] >= 0) continue;
      depth[g] = depth[queue[q]] + 1;
      parent[g] = queue[q];
      queue.push_back(g);
    }
  }
  return depth;
}

}  // namespace

Complex act(const Mobius& m, Complex z) { return (m(0, 0) * z + m(0, 1)) / (m(1, 0) * z + m(1, 1)); }

Mobius frame(Complex a, Complex b) {
  const Complex w = (b - a) / (1.0 - std::conj(a) * b);  // T_a^{-1}(b)
  const double theta = std::arg(w);
  const double s = 1 / std::sqrt(1 - std::norm(a));
  Mobius T;
  T << s, s * a, s * std::conj(a), s;
  Mobius R;
  R << std::polar(1.0, theta / 2), 0, 0, std::polar(1.0, -theta / 2);
  return T * R;
}

HyperbolicLayout layout_hyperbolic(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                                   const EdgeData<char>& cut, Halfedge root) {
  if (static_cast<int>(lengths.size()) != mesh.num_edges())
    throw InvalidInput(fmt::format("layout_hyperbolic: {} lengths for {} edges", lengths.size(),
                                   mesh.num_edges()));
  HyperbolicLayout out;
  out.corner = CornerData<Vec2>(static_cast<std::size_t>(mesh.num_corners()), Vec2::Zero());
  out.vertex = VertexData<Vec2>(static_cast<std::size_t>(mesh.num_vertices()), Vec2::Zero());
  if (mesh.num_faces() == 0) return out;
  // The root: the middle of a longest path of the dual tree (two sweeps).
  std::vector<int> parent;
  std::vector<int> d0 = bfs(mesh, cut, 0, parent);
  const int far1 = static_cast<int>(std::max_element(d0.begin(), d0.end()) - d0.begin());
  std::vector<int> d1 = bfs(mesh, cut, far1, parent);
  int mid = static_cast<int>(std::max_element(d1.begin(), d1.end()) - d1.begin());
  for (int steps = d1[mid] / 2; steps > 0; --steps) mid = parent[mid];
  if (root.valid()) mid = mesh.face(root).idx;
  out.root_face = mid;

  auto length = [&](Halfedge h) { return lengths[SurfaceMesh::edge(h)]; };
  auto start = [&](Halfedge h) { return std::pair{Vec2(0, 0), Vec2(std::tanh(length(h) / 2), 0)}; };
  // The third corner of the face of h from a = tail(h), b = tip(h), on the left of a -> b.
  auto apex = [&](Halfedge h, const Vec2& a, const Vec2& b) {
    const Halfedge hn = mesh.next(h), hp = mesh.next(hn);
    const Lengths3 l = {length(h), length(hn), length(hp)};  // opposite apex, a, b
    if (!is_valid_triangle(Geometry::hyperbolic, l))
      throw InvalidInput(fmt::format("layout_hyperbolic: face {} is no hyperbolic triangle",
                                     mesh.face(h).idx));
    const Angles3 t = triangle_angles(Geometry::hyperbolic, l);  // t[1] at a
    const Complex c = act(frame(to_complex(a), to_complex(b)),
                          std::polar(std::tanh(length(hp) / 2), t[1]));
    return Vec2(c.real(), c.imag());
  };
  layout_detail::develop(mesh, cut, start, apex, out,
                         root.valid() ? root : mesh.halfedge(Face(mid)));
  return out;
}

namespace {

// holonomy() for lengths in double or long double.
template <class Real>
MobiusL holonomy_impl(const SurfaceMesh& mesh, const EdgeData<Real>& lengths, Vertex base,
                      const std::vector<Halfedge>& loop) {
  using L = long double;
  using CL = std::complex<L>;
  // frame() in long double.
  auto frame_l = [](CL a, CL b) {
    const CL w = (b - a) / (L(1) - std::conj(a) * b);
    const L theta = std::arg(w);
    const L s = 1 / std::sqrt(1 - std::norm(a));
    MobiusL T, R;
    T << s, s * a, s * std::conj(a), s;
    R << std::polar(L(1), theta / 2), CL(0), CL(0), std::polar(L(1), -theta / 2);
    return MobiusL(T * R);
  };
  auto half = [&](Halfedge h) { return std::tanh(static_cast<L>(lengths[SurfaceMesh::edge(h)]) / 2); };
  auto length = [&](Halfedge h) { return static_cast<L>(lengths[SurfaceMesh::edge(h)]); };
  // The developed face is tracked by one of its halfedges h and the isometry F from its canonical
  // placement (tail(h) at 0, tip(h) on the positive real axis) to the current copy. Every step is
  // computed in canonical coordinates near 0 and composed into F, so no point is ever developed
  // near the ideal boundary, where the disk model loses precision.
  struct Placed {
    Halfedge h;
    MobiusL F;
  };
  auto apex = [&](Halfedge h) {  // the third corner in the canonical placement of h
    const Halfedge hn = mesh.next(h), hp = mesh.next(hn);
    // The angle at tail(h), opposite A = l(next h), by the hyperbolic half-angle law in long
    // double: tan^2(alpha / 2) = sinh(s - b) sinh(s - c) / (sinh(s) sinh(s - a)).
    const L A = length(hn), B = length(h), C = length(hp), S = (A + B + C) / 2;
    if (!(S - A > 0) || !(S - B > 0) || !(S - C > 0))
      throw InvalidInput(
          fmt::format("holonomy: face {} is no hyperbolic triangle", mesh.face(h).idx));
    const L alpha = 2 * std::atan(std::sqrt(std::sinh(S - B) * std::sinh(S - C) /
                                            (std::sinh(S) * std::sinh(S - A))));
    return std::polar(half(hp), alpha);
  };
  auto normalize = [&](const Placed& q, Halfedge want) {
    if (want == q.h) return q;
    const CL a(0, 0), b(half(q.h), 0), c = apex(q.h);
    if (want == mesh.next(q.h)) return Placed{want, MobiusL(q.F * frame_l(b, c))};
    return Placed{want, MobiusL(q.F * frame_l(c, a))};
  };
  // Into the face across q.h: its twin runs tip -> tail.
  auto cross = [&](const Placed& q) {
    const CL a(0, 0), b(half(q.h), 0);
    return Placed{SurfaceMesh::twin(q.h), MobiusL(q.F * frame_l(b, a))};
  };
  // Clockwise about a vertex from outgoing halfedge `from` (of the current face) to `to`:
  // crossing each outgoing halfedge y enters face(twin(y)), whose halfedge out of the vertex is
  // next(twin(y)).
  auto turn = [&](Placed q, Halfedge from, Halfedge to) {
    q = normalize(q, from);
    Halfedge y = from;
    int guard = 0;
    while (y != to) {
      q = cross(q);
      y = mesh.next(SurfaceMesh::twin(y));
      q = normalize(q, y);
      if (++guard > mesh.num_halfedges()) throw InvalidInput("holonomy: turning never ends");
    }
    return q;
  };
  const Halfedge y0 = mesh.halfedge(base);
  Placed p{y0, MobiusL::Identity()};
  Halfedge out = y0;
  for (Halfedge h : loop) {
    p = turn(p, out, h);
    out = mesh.next(h);  // along h: the outgoing halfedge at its tip in face(h)
  }
  p = turn(p, out, y0);
  return p.F;
}

}  // namespace

MobiusL holonomy(const SurfaceMesh& mesh, const EdgeData<double>& lengths, Vertex base,
                 const std::vector<Halfedge>& loop) {
  return holonomy_impl(mesh, lengths, base, loop);
}

MobiusL holonomy(const SurfaceMesh& mesh, const EdgeData<long double>& lengths, Vertex base,
                 const std::vector<Halfedge>& loop) {
  return holonomy_impl(mesh, lengths, base, loop);
}

}  // namespace ricci
