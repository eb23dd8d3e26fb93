#include "ricci/layout/hyperbolic_layout.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "ricci/error.hpp"
#include "ricci/geometry/triangle.hpp"
#include "develop.hpp"
#include "developer.hpp"

namespace ricci {
namespace {

using Complex = std::complex<double>;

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
std::complex<long double> act(const MobiusL& m, std::complex<long double> z) {
  // num conj(den) / |den|^2: one real division instead of libgcc's scaled complex one (__divxc3),
  // whose scaling long double's exponent range does not need here.
  const std::complex<long double> num = m(0, 0) * z + m(0, 1), den = m(1, 0) * z + m(1, 1);
  const long double x = den.real(), y = den.imag(), n = x * x + y * y;
  return {(num.real() * x + num.imag() * y) / n, (num.imag() * x - num.real() * y) / n};
}

double hyperbolic_distance(Complex z, Complex w) {
  const double t = std::abs(z - w) / std::abs(1.0 - std::conj(z) * w);
  return 2 * std::atanh(std::min(t, 1.0 - 1e-16));
}

bool same_isometry(const Mobius& a, const Mobius& b, double tolerance) {
  const double scale = std::max(1.0, a.cwiseAbs().maxCoeff());
  return std::min((a - b).cwiseAbs().maxCoeff(), (a + b).cwiseAbs().maxCoeff()) <
         tolerance * scale;
}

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
  // The root face: root's, else a central one (halfway along a longest breadth-first path).
  int mid = root.valid() ? mesh.face(root).idx : -1;
  if (mid < 0) {
    std::vector<int> parent;
    std::vector<int> d0 = bfs(mesh, cut, 0, parent);
    const int far1 = static_cast<int>(std::max_element(d0.begin(), d0.end()) - d0.begin());
    std::vector<int> d1 = bfs(mesh, cut, far1, parent);
    mid = static_cast<int>(std::max_element(d1.begin(), d1.end()) - d1.begin());
    for (int steps = d1[mid] / 2; steps > 0; --steps) mid = parent[mid];
  }
  out.root_face = mid;

  auto length = [&](Halfedge h) { return lengths[SurfaceMesh::edge(h)]; };
  auto start = [&](Halfedge h) { return std::pair{Vec2(0, 0), Vec2(std::tanh(length(h) / 2), 0)}; };
  // The third corner of the face of h in h's frame (tail(h) at 0, tip(h) on the positive real
  // axis), and then from a = tail(h), b = tip(h), on the left of a -> b: frame(a, b)(w), that is
  // T_a(u w) with T_a(z) = (z + a) / (1 + conj(a) z) and u = w' / |w'| the direction of
  // w' = T_a^-1(b) = (b - a) / (1 - conj(a) b) (frame()'s rotation, without its angle).
  auto local = [&](Halfedge h) {
    const Halfedge hn = mesh.next(h), hp = mesh.next(hn);
    const Lengths3 l = {length(h), length(hn), length(hp)};  // opposite apex, a, b
    if (!is_valid_triangle(Geometry::hyperbolic, l))
      throw InvalidInput(fmt::format("layout_hyperbolic: face {} is no hyperbolic triangle",
                                     mesh.face(h).idx));
    const double t1 = triangle_angle(Geometry::hyperbolic, l, 1);  // at a
    const Complex c = std::polar(std::tanh(length(hp) / 2), t1);
    return Vec2(c.real(), c.imag());
  };
  // In real arithmetic: u is the direction of (b - a) conj(1 - conj(a) b) (the denominator of w'
  // is a positive real), and T_a(z) = (z + a) conj(r) / |r|^2 with r = 1 + conj(a) z.
  auto place = [](Halfedge, const Vec2& a, const Vec2& b, const Vec2& w) {
    const double qx = 1 - (a.x() * b.x() + a.y() * b.y()), qy = a.y() * b.x() - a.x() * b.y();
    const double ex = b.x() - a.x(), ey = b.y() - a.y();
    double ux = ex * qx + ey * qy, uy = ey * qx - ex * qy;  // (b - a) conj(q)
    const double n = std::sqrt(ux * ux + uy * uy);
    if (n > 0) {
      ux /= n, uy /= n;
    } else {
      ux = 1, uy = 0;
    }
    const double zx = ux * w.x() - uy * w.y(), zy = ux * w.y() + uy * w.x();  // u w
    const double rx = 1 + a.x() * zx + a.y() * zy, ry = a.x() * zy - a.y() * zx;  // 1 + conj(a) z
    const double px = zx + a.x(), py = zy + a.y(), rr = rx * rx + ry * ry;
    return Vec2((px * rx + py * ry) / rr, (py * rx - px * ry) / rr);
  };
  layout_detail::develop<layout_detail::Schedule::parallel_local>(
      mesh, cut, start, local, place, out, root.valid() ? root : mesh.halfedge(Face(mid)));
  return out;
}

namespace {

using L = long double;
using CL = std::complex<L>;

// Mat2 -> Eigen.
MobiusL to_eigen(const quad::Mat2<L>& m) {
  MobiusL r;
  r << m.a, m.b, m.c, m.d;
  return r;
}

template <class Real>
using Dev = layout_detail::Developer<Real, L>;

template <class Real>
MobiusL holonomy_impl(const SurfaceMesh& mesh, const EdgeData<Real>& lengths, Vertex base,
                      const std::vector<Halfedge>& loop) {
  return to_eigen(Dev<Real>{mesh, lengths}.holonomy(base, loop));
}

L cross2(CL a, CL b) { return a.real() * b.imag() - a.imag() * b.real(); }
CL klein(CL z) { return L(2) * z / (L(1) + std::norm(z)); }
CL poincare(CL k) { return k / (L(1) + std::sqrt(std::max(L(0), 1 - std::norm(k)))); }

}  // namespace

MobiusL holonomy(const SurfaceMesh& mesh, const EdgeData<double>& lengths, Vertex base,
                 const std::vector<Halfedge>& loop) {
  return holonomy_impl(mesh, lengths, base, loop);
}

MobiusL holonomy(const SurfaceMesh& mesh, const EdgeData<long double>& lengths, Vertex base,
                 const std::vector<Halfedge>& loop) {
  return holonomy_impl(mesh, lengths, base, loop);
}

MobiusL develop_path(const SurfaceMesh& mesh, const EdgeData<double>& lengths, Halfedge from_ref,
                     Halfedge start, const std::vector<Halfedge>& crossings, Halfedge end,
                     Halfedge to_ref) {
  const Dev<double> d{mesh, lengths};
  if (mesh.tail(from_ref) != mesh.tail(start) || mesh.tail(end) != mesh.tail(to_ref))
    throw InvalidInput("develop_path: the reference halfedges leave other vertices");
  Dev<double>::Placed p = d.turn({from_ref, quad::Mat2<L>::identity()}, from_ref, start);
  for (Halfedge x : crossings) {
    if (mesh.face(x) != mesh.face(p.h) || mesh.is_boundary(SurfaceMesh::twin(x)))
      throw InvalidInput(fmt::format("develop_path: halfedge {} is not on face {}", x.idx,
                                     mesh.face(p.h).idx));
    p = d.cross(d.normalize(p, x));
  }
  if (mesh.face(end) != mesh.face(p.h))
    throw InvalidInput(fmt::format("develop_path: the path ends in face {}, not {}",
                                   mesh.face(p.h).idx, mesh.face(end).idx));
  return to_eigen(d.turn(d.normalize(p, end), end, to_ref).F);
}

std::optional<MobiusL> develop_deck_transformation(const SurfaceMesh& mesh,
                                                  const EdgeData<long double>& lengths,
                                                  Vertex base, const MobiusL& approx,
                                                  int max_faces) {
  using D = Dev<long double>;
  const D d{mesh, lengths};
  const Halfedge y0 = mesh.halfedge(base);
  D::Placed p{y0, quad::Mat2<L>::identity()};
  // The start: the base face's Klein centroid (its canonical placement is the identity frame).
  CL corners[3] = {CL(0), CL(d.half(y0), 0), d.apex(y0)};
  const CL start = poincare((klein(corners[0]) + klein(corners[1]) + klein(corners[2])) / L(3));
  const CL target = act(approx, start);
  CL entry = start;  // in the current face's canonical coordinates
  int entered = -1;  // the side of the current face the walk came in through (0: p.h)
  for (int step = 0; step <= max_faces; ++step) {
    const CL a(0), b(d.half(p.h), 0), c = d.apex(p.h);
    const CL K[3] = {klein(a), klein(b), klein(c)};
    const CL s = klein(entry), t = klein(p.F.inverse_det1().act(target));
    // Sides: 0 = p.h (a -> b), 1 = next (b -> c), 2 = prev (c -> a). Leave through the first
    // side the segment s -> t crosses, other than the one it came in through.
    int side = -1;
    L best = 2;
    for (int k = 0; k < 3; ++k) {
      if (k == entered) continue;
      const CL u0 = K[k], u1 = K[(k + 1) % 3], r = t - s, e = u1 - u0;
      const L den = cross2(r, e);
      if (den == 0) continue;
      const L tt = cross2(u0 - s, e) / den, uu = cross2(u0 - s, r) / den;
      if (tt > 0 && tt <= 1 && uu >= 0 && uu <= 1 && tt < best) {
        best = tt;
        side = k;
      }
    }
    if (side < 0) {  // the target is in this face
      if (mesh.face(p.h) != mesh.face(y0)) return std::nullopt;
      return to_eigen(d.normalize(p, y0).F);
    }
    const Halfedge exit = side == 0 ? p.h : side == 1 ? mesh.next(p.h) : mesh.next(mesh.next(p.h));
    const CL x = poincare(s + best * (t - s));
    // Into the neighbour: F_new = F R1 R2; the exit point in the new canonical coordinates.
    const quad::Mat2<L> R = d.rebase(p.h, exit) * d.across(exit);
    entry = R.inverse_det1().act(x);
    p = D::Placed{SurfaceMesh::twin(exit), p.F * R};
    entered = 0;
  }
  return std::nullopt;
}

}  // namespace ricci
