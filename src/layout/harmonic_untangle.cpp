#include "ricci/layout/harmonic_untangle.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>

#include "ricci/error.hpp"
#include "ricci/layout/untangle.hpp"

namespace ricci {
namespace {

using Complex = std::complex<double>;

// z seen from x: the isometry taking x to 0.
Complex from(Complex x, Complex z) { return (z - x) / (1.0 - std::conj(x) * z); }
Complex back_to(Complex x, Complex q) { return (q + x) / (1.0 + std::conj(x) * q); }

// log_0 and exp_0 of the Poincare disk: |log_0 z| = d(0, z) = 2 atanh |z|.
Complex log0(Complex q) {
  const double r = std::abs(q);
  return r > 0 ? q * (2 * std::atanh(std::min(r, 1 - 1e-16)) / r) : Complex(0);
}
Complex exp0(Complex v) {
  const double r = std::abs(v);
  return r > 0 ? v * (std::tanh(r / 2) / r) : Complex(0);
}


}  // namespace

HarmonicUntangleResult harmonic_untangle(const SurfaceMesh& mesh, DomainPlacement& placement,
                                         int max_sweeps, double tolerance) {
  const auto nf = static_cast<std::size_t>(mesh.num_faces());
  const auto nv = static_cast<std::size_t>(mesh.num_vertices());
  const auto nh = static_cast<std::size_t>(mesh.num_halfedges());
  if (placement.corner_uv.size() != 3 * nf || placement.corner_frame.size() != 3 * nf ||
      placement.offset.size() != nv || placement.edge_frame.size() != nh)
    throw InvalidInput(fmt::format(
        "harmonic_untangle: {} corners, {} frames, {} offsets and {} edge frames for {} faces, "
        "{} vertices and {} halfedges",
        placement.corner_uv.size(), placement.corner_frame.size(), placement.offset.size(),
        placement.edge_frame.size(), nf, nv, nh));
  std::vector<Complex>& x = placement.offset;
  auto corner_index = [&](Halfedge h) { return static_cast<std::size_t>(mesh.corner(h).idx); };
  auto position = [&](std::size_t c, Vertex v) {
    return act(placement.corner_frame[c], x[static_cast<std::size_t>(v.idx)]);
  };
  auto flipped = [&]() {
    int count = 0;
    for (Face f : mesh.faces()) {
      const Halfedge h0 = mesh.halfedge(f), h1 = mesh.next(h0), h2 = mesh.next(h1);
      const Complex a = position(corner_index(h0), mesh.tail(h0)),
                    b = position(corner_index(h1), mesh.tail(h1)),
                    c = position(corner_index(h2), mesh.tail(h2));
      count += !(((b - a) * std::conj(c - a)).imag() < 0);  // ccw: Im(conj(b - a) (c - a)) > 0
    }
    return count;
  };
  HarmonicUntangleResult result;
  result.flipped_before = flipped();
  const std::vector<Mobius>& g = placement.edge_frame;  // tip's frame in the tail's
  for (Edge e : mesh.edges()) {
    const Halfedge h = SurfaceMesh::halfedge(e), t = SurfaceMesh::twin(h);
    if (mesh.is_boundary(h) || mesh.is_boundary(t)) continue;
    result.inconsistent_edges +=
        !same_isometry(g[static_cast<std::size_t>(h.idx)],
                       inverse_det1(g[static_cast<std::size_t>(t.idx)]));
  }
  if (result.inconsistent_edges > 0 || result.flipped_before == 0) {
    result.flipped_after = result.flipped_before;
    return result;
  }
  auto neighbour = [&](Halfedge h) {  // tip(h) in tail(h)'s frame
    return act(g[static_cast<std::size_t>(h.idx)], x[static_cast<std::size_t>(mesh.tip(h).idx)]);
  };
  // Mean value weights of the drawing as it is, per halfedge (tail -> tip).
  std::vector<double> half_tan(3 * nf, 0);  // tan(alpha / 2) at each corner
  for (Halfedge h : mesh.halfedges()) {
    if (mesh.is_boundary(h)) continue;
    const Complex xi = x[static_cast<std::size_t>(mesh.tail(h).idx)];
    const Complex p = from(xi, neighbour(h));
    const Halfedge back = mesh.prev(h);  // tip(back) = tail(h): its tail is the third vertex
    const Complex q = from(xi, act(inverse_det1(g[static_cast<std::size_t>(back.idx)]),
                                   x[static_cast<std::size_t>(mesh.tail(back).idx)]));
    const double alpha = std::abs(std::arg(q / p));
    half_tan[corner_index(h)] = std::tan(std::min(alpha, std::numbers::pi - 1e-6) / 2);
  }
  std::vector<double> weight(nh, 0);
  for (Halfedge h : mesh.halfedges()) {
    if (mesh.is_boundary(h)) continue;
    const Complex xi = x[static_cast<std::size_t>(mesh.tail(h).idx)];
    const double d = std::max(hyperbolic_distance(xi, neighbour(h)), 1e-300);
    // The angles at tail(h) of face(h) and of the face across h (where next(twin h) leaves it).
    const Halfedge other = mesh.next(SurfaceMesh::twin(h));
    weight[static_cast<std::size_t>(h.idx)] =
        (half_tan[corner_index(h)] + half_tan[corner_index(other)]) / d;
  }
  std::vector<char> active(nv, 0);
  for (Vertex v : mesh.vertices()) active[static_cast<std::size_t>(v.idx)] = !mesh.is_isolated(v);
  std::vector<Complex> start = x;
  for (int sweep = 0; sweep < max_sweeps; ++sweep) {
    double largest = 0;
    for (Vertex v : mesh.vertices()) {
      if (!active[static_cast<std::size_t>(v.idx)]) continue;
      const Complex xi = x[static_cast<std::size_t>(v.idx)];
      Complex sum = 0;
      double total = 0;
      mesh.for_each_outgoing(v, [&](Halfedge h) {
        const double w = weight[static_cast<std::size_t>(h.idx)];
        sum += w * log0(from(xi, neighbour(h)));
        total += w;
      });
      if (!(total > 0)) continue;
      const Complex step = sum / total;
      largest = std::max(largest, std::abs(step));
      x[static_cast<std::size_t>(v.idx)] = back_to(xi, exp0(step));
    }
    result.sweeps = sweep + 1;
    if (largest < tolerance || (sweep % 10 == 9 && flipped() == 0)) break;
  }
  for (std::size_t v = 0; v < nv; ++v) {
    const double moved = hyperbolic_distance(start[v], x[v]);
    result.max_move = std::max(result.max_move, moved);
    result.moved_vertices += moved > 1e-6;
  }
  for (Face f : mesh.faces()) {
    const auto vs = mesh.face_vertices(f);
    for (std::size_t k = 0; k < 3; ++k) {
      const std::size_t c = 3 * static_cast<std::size_t>(f.idx) + k;
      const Complex z = position(c, vs[k]);
      placement.corner_uv[c] = Vec2(z.real(), z.imag());
    }
  }
  result.flipped_after = flipped();
  return result;
}

namespace {

// Faces inverted when drawn straight in the Poincare disk (klein: in the Klein model, where the
// straight drawing is the geodesic one).
int count_flipped(const SurfaceMesh& mesh, const std::vector<Vec2>& uv, bool klein = false) {
  int count = 0;
  auto point = [&](const Vec2& p) { return klein ? Vec2(2 * p / (1 + p.squaredNorm())) : p; };
  for (Face f : mesh.faces()) {
    const std::size_t c = 3 * static_cast<std::size_t>(f.idx);
    const Vec2 a = point(uv[c]), e1 = point(uv[c + 1]) - a, e2 = point(uv[c + 2]) - a;
    count += !(e1.x() * e2.y() - e1.y() * e2.x() > 0);
  }
  return count;
}

void redraw(const SurfaceMesh& mesh, DomainPlacement& placement) {
  for (Face f : mesh.faces()) {
    const auto vs = mesh.face_vertices(f);
    for (std::size_t k = 0; k < 3; ++k) {
      const std::size_t c = 3 * static_cast<std::size_t>(f.idx) + k;
      const Complex z =
          act(placement.corner_frame[c], placement.offset[static_cast<std::size_t>(vs[k].idx)]);
      placement.corner_uv[c] = Vec2(z.real(), z.imag());
    }
  }
}

}  // namespace

int untangle_straight(const SurfaceMesh& mesh, DomainPlacement& placement) {
  const auto nf = static_cast<std::size_t>(mesh.num_faces());
  const auto nv = static_cast<std::size_t>(mesh.num_vertices());
  if (placement.corner_uv.size() != 3 * nf || placement.corner_frame.size() != 3 * nf ||
      placement.offset.size() != nv ||
      placement.edge_frame.size() != static_cast<std::size_t>(mesh.num_halfedges()))
    throw InvalidInput("untangle_straight: the placement does not match the mesh");
  int total = count_flipped(mesh, placement.corner_uv);
  const int geodesic = count_flipped(mesh, placement.corner_uv, true);
  int moved = 0;
  for (Face f : mesh.faces()) {
    if (total == 0) break;
    auto inverted = [&](Face g) {
      const std::size_t c = 3 * static_cast<std::size_t>(g.idx);
      const Vec2 e1 = placement.corner_uv[c + 1] - placement.corner_uv[c],
                 e2 = placement.corner_uv[c + 2] - placement.corner_uv[c];
      return !(e1.x() * e2.y() - e1.y() * e2.x() > 0);
    };
    for (int rings = 1; rings <= 32 && inverted(f); rings *= 2) {
      // The region, lifted to the disk: faces within 2 * rings steps of f, each placed next to
      // the one it was reached from; a vertex met with two frames (the region wraps around a
      // handle) gets two copies, both held.
      struct Copy {
        int vertex;
        Mobius frame;
      };
      std::vector<Copy> copies;
      std::vector<std::vector<int>> copies_of(nv);
      auto copy_of = [&](int v, const Mobius& F) {
        for (int c : copies_of[static_cast<std::size_t>(v)]) {
          if (same_isometry(copies[static_cast<std::size_t>(c)].frame, F, 1e-6)) return c;
        }
        copies.push_back({v, F});
        copies_of[static_cast<std::size_t>(v)].push_back(static_cast<int>(copies.size()) - 1);
        return static_cast<int>(copies.size()) - 1;
      };
      std::vector<int> face_depth(nf, -1);
      std::vector<std::array<int, 3>> lifted(nf);  // copy per corner (slot order)
      std::vector<int> queue{f.idx};
      face_depth[static_cast<std::size_t>(f.idx)] = 0;
      {
        const auto fv = mesh.face_vertices(f);
        for (std::size_t k = 0; k < 3; ++k)
          lifted[static_cast<std::size_t>(f.idx)][k] =
              copy_of(fv[k].idx, placement.corner_frame[3 * static_cast<std::size_t>(f.idx) + k]);
      }
      auto slot = [&](Face g, Vertex v) {
        const auto vs = mesh.face_vertices(g);
        return vs[0] == v ? 0 : vs[1] == v ? 1 : 2;
      };
      for (std::size_t q = 0; q < queue.size(); ++q) {
        const Face g(queue[q]);
        if (face_depth[static_cast<std::size_t>(g.idx)] >= 2 * rings) continue;
        const Halfedge h0 = mesh.halfedge(g);
        for (Halfedge h : {h0, mesh.next(h0), mesh.next(mesh.next(h0))}) {
          const Halfedge t = SurfaceMesh::twin(h);
          if (mesh.is_boundary(t)) continue;
          const Face n = mesh.face(t);
          if (face_depth[static_cast<std::size_t>(n.idx)] >= 0) continue;
          face_depth[static_cast<std::size_t>(n.idx)] = face_depth[static_cast<std::size_t>(g.idx)] + 1;
          const Vertex a = mesh.tail(h), b = mesh.tip(h);
          const int ca = lifted[static_cast<std::size_t>(g.idx)][static_cast<std::size_t>(slot(g, a))];
          const int cb = lifted[static_cast<std::size_t>(g.idx)][static_cast<std::size_t>(slot(g, b))];
          const Halfedge to_c = mesh.next(t);  // a -> c in n
          const Mobius Fc = copies[static_cast<std::size_t>(ca)].frame *
                            placement.edge_frame[static_cast<std::size_t>(to_c.idx)];
          std::array<int, 3>& l = lifted[static_cast<std::size_t>(n.idx)];
          l[static_cast<std::size_t>(slot(n, a))] = ca;
          l[static_cast<std::size_t>(slot(n, b))] = cb;
          l[static_cast<std::size_t>(slot(n, mesh.tip(to_c)))] = copy_of(mesh.tip(to_c).idx, Fc);
          queue.push_back(n.idx);
        }
      }
      std::vector<Triangle> patch;
      for (int g : queue) patch.push_back(lifted[static_cast<std::size_t>(g)]);
      const auto nc = copies.size();
      std::optional<SurfaceMesh> sub;
      try {
        sub.emplace(static_cast<int>(nc), patch);
      } catch (const TopologyError&) {
        break;
      }
      std::vector<Vec2> uv(nc, Vec2::Zero());
      std::vector<char> pinned(nc, 1);
      for (Vertex c : sub->vertices()) {
        const Copy& copy = copies[static_cast<std::size_t>(c.idx)];
        const Complex z = act(copy.frame, placement.offset[static_cast<std::size_t>(copy.vertex)]);
        uv[static_cast<std::size_t>(c.idx)] = Vec2(z.real(), z.imag());
        pinned[static_cast<std::size_t>(c.idx)] =
            sub->is_boundary(c) || copies_of[static_cast<std::size_t>(copy.vertex)].size() > 1;
      }
      const UntangleResult r = untangle(*sub, uv, pinned);
      if (r.flipped_after >= r.flipped_before) continue;
      const std::vector<Complex> before = placement.offset;
      int changed = 0;
      for (Vertex c : sub->vertices()) {
        const auto i = static_cast<std::size_t>(c.idx);
        if (pinned[i] || !(uv[i].norm() < 1)) continue;
        const Copy& copy = copies[i];
        const Complex x = act(inverse_det1(copy.frame), Complex(uv[i].x(), uv[i].y()));
        const auto v = static_cast<std::size_t>(copy.vertex);
        if (std::abs(x - placement.offset[v]) > 0) ++changed;
        placement.offset[v] = x;
      }
      redraw(mesh, placement);
      const int now = count_flipped(mesh, placement.corner_uv);
      if (now < total && count_flipped(mesh, placement.corner_uv, true) <= geodesic) {
        total = now;
        moved += changed;
      } else {
        placement.offset = before;
        redraw(mesh, placement);
      }
    }
  }
  return moved;
}

int unfold_straight(const SurfaceMesh& mesh, DomainPlacement& placement, int max_sweeps) {
  const auto nf = static_cast<std::size_t>(mesh.num_faces());
  const auto nv = static_cast<std::size_t>(mesh.num_vertices());
  if (placement.corner_uv.size() != 3 * nf || placement.corner_frame.size() != 3 * nf ||
      placement.offset.size() != nv)
    throw InvalidInput("unfold_straight: the placement does not match the mesh");
  std::vector<Complex>& x = placement.offset;
  auto corner_z = [&](std::size_t c, std::size_t v) { return act(placement.corner_frame[c], x[v]); };
  auto area = [&](Face f) {
    const auto vs = mesh.face_vertices(f);
    const std::size_t c = 3 * static_cast<std::size_t>(f.idx);
    const Complex a = corner_z(c, static_cast<std::size_t>(vs[0].idx)),
                  b = corner_z(c + 1, static_cast<std::size_t>(vs[1].idx)),
                  d = corner_z(c + 2, static_cast<std::size_t>(vs[2].idx));
    return 0.5 * (std::conj(b - a) * (d - a)).imag();
  };
  // Targets: a thin positive triangle for the inverted faces (1e-4 of the square of its longest
  // straight side); the others must not get thinner than half of what they are.
  std::vector<double> target(nf, 0);
  std::vector<int> inverted_faces;
  for (Face f : mesh.faces()) {
    const std::size_t c = 3 * static_cast<std::size_t>(f.idx);
    const Vec2 &a = placement.corner_uv[c], &b = placement.corner_uv[c + 1], &d = placement.corner_uv[c + 2];
    const double side = std::max({(b - a).norm(), (d - b).norm(), (a - d).norm()});
    const double a0 = area(f);
    target[static_cast<std::size_t>(f.idx)] =
        std::max(a0 > 0 ? std::min(1e-4 * side * side, 0.5 * a0) : 1e-4 * side * side, 1e-300);
    if (!(a0 > 0)) inverted_faces.push_back(f.idx);
  }
  if (inverted_faces.empty()) return 0;
  // The free vertices: within 2 rings of an inverted face.
  std::vector<int> free;
  std::vector<char> is_free(nv, 0);
  auto free_around = [&](const std::vector<int>& faces) {
    std::vector<int> depth(nv, -1), frontier;
    for (int f : faces)
      for (Vertex v : mesh.face_vertices(Face(f)))
        if (depth[static_cast<std::size_t>(v.idx)] < 0) {
          depth[static_cast<std::size_t>(v.idx)] = 0;
          frontier.push_back(v.idx);
        }
    for (int d = 1; d <= 2; ++d) {
      std::vector<int> next;
      for (int v : frontier)
        mesh.for_each_outgoing(Vertex(v), [&](Halfedge h) {
          const auto w = static_cast<std::size_t>(mesh.tip(h).idx);
          if (depth[w] < 0) {
            depth[w] = d;
            next.push_back(static_cast<int>(w));
          }
        });
      frontier = std::move(next);
    }
    for (std::size_t v = 0; v < nv; ++v)
      if (depth[v] >= 0 && !is_free[v]) {
        is_free[v] = 1;
        free.push_back(static_cast<int>(v));
      }
  };
  free_around(inverted_faces);
  const std::vector<Complex> start = x;
  auto penalty = [&](Face f) {
    const double t = target[static_cast<std::size_t>(f.idx)];
    const double gap = std::max(0.0, t - area(f)) / t;
    return gap * gap;
  };
  auto local_energy = [&](Vertex v) {
    double e = 0;
    mesh.for_each_outgoing(v, [&](Halfedge h) { e += penalty(mesh.face(h)); });
    return e;
  };
  int sweeps = 0;
  for (; sweeps < max_sweeps; ++sweeps) {
    bool any_inverted = false;
    for (int f : inverted_faces) any_inverted = any_inverted || !(area(Face(f)) > 0);
    if (!any_inverted) {
      bool all = true;
      for (Face f : mesh.faces()) all = all && area(f) > 0;
      if (all) break;
      inverted_faces.clear();
      for (Face f : mesh.faces())
        if (!(area(f) > 0)) inverted_faces.push_back(f.idx);
      free_around(inverted_faces);
    }
    for (int vi : free) {
      const Vertex v(vi);
      const auto i = static_cast<std::size_t>(vi);
      // The gradient of the faces' penalties in v's frame (z = F(x), dz = F'(x) dx).
      Complex grad = 0;
      double scale = std::numeric_limits<double>::infinity();
      mesh.for_each_outgoing(v, [&](Halfedge h) {
        const Face f = mesh.face(h);
        const double t = target[static_cast<std::size_t>(f.idx)];
        const double gap = std::max(0.0, t - area(f)) / t;
        const std::size_t c = static_cast<std::size_t>(mesh.corner(h).idx);
        const Complex z = corner_z(c, i);
        const Complex zn = corner_z(static_cast<std::size_t>(mesh.corner(mesh.next(h)).idx),
                                    static_cast<std::size_t>(mesh.tip(h).idx));
        const Complex zp = corner_z(static_cast<std::size_t>(mesh.corner(mesh.prev(h)).idx),
                                    static_cast<std::size_t>(mesh.tail(mesh.prev(h)).idx));
        // d area / d z at the first corner of (z, zn, zp): 1/2 (Y_n - Y_p, X_p - X_n).
        const Complex dA(0.5 * (zn.imag() - zp.imag()), 0.5 * (zp.real() - zn.real()));
        const Mobius& F = placement.corner_frame[c];
        const Complex fp = 1.0 / ((F(1, 0) * x[i] + F(1, 1)) * (F(1, 0) * x[i] + F(1, 1)));
        if (gap > 0) grad += (-2 * gap / t) * std::conj(fp) * dA;
        scale = std::min(scale, std::abs(zn - z) / std::max(std::abs(fp), 1e-300));
      });
      if (!(std::abs(grad) > 0) || !std::isfinite(scale)) continue;
      const double e0 = local_energy(v);
      const Complex x0 = x[i];
      double step = 0.2 * scale / std::abs(grad);
      for (int k = 0; k < 30; ++k, step /= 2) {
        x[i] = x0 - step * grad;
        if (std::abs(x[i]) < 0.99 && local_energy(v) < e0) break;
        x[i] = x0;
      }
    }
  }
  int moved = 0;
  for (int v : free) moved += x[static_cast<std::size_t>(v)] != start[static_cast<std::size_t>(v)];
  redraw(mesh, placement);
  return moved;
}

}  // namespace ricci
