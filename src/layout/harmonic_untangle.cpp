#include "ricci/layout/harmonic_untangle.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "ricci/error.hpp"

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

bool same_isometry(const Mobius& a, const Mobius& b) {
  const double scale = std::max(1.0, a.cwiseAbs().maxCoeff());
  return std::min((a - b).cwiseAbs().maxCoeff(), (a + b).cwiseAbs().maxCoeff()) < 1e-7 * scale;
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
    const double d = std::max(std::abs(log0(from(xi, neighbour(h)))), 1e-300);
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
    const double moved = std::abs(log0(from(start[v], x[v])));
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

}  // namespace ricci
