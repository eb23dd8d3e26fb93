#include "ricci/flow/delaunay_flips.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>

#include "ricci/flow/metric_state.hpp"

namespace ricci {
namespace {

// Lambda-length of edge e: sqrt(Q) (= l in E2, sinh(l/2) in H2 for vertex scaling).
double lambda_length(const SurfaceMesh& mesh, const ConformalStructure& cs,
                     const VertexData<double>& u, Edge e) {
  const Halfedge h = SurfaceMesh::halfedge(e);
  return std::sqrt(2 * cs.eta[e] * std::exp(u[mesh.tail(h)] + u[mesh.tip(h)]));
}

double length_of_lambda(Geometry g, double L) {
  return g == Geometry::euclidean ? L : 2 * std::asinh(L);
}

bool should_flip(const SurfaceMesh& mesh, const ConformalStructure& cs, const VertexData<double>& u,
                 Edge e) {
  const Halfedge h = SurfaceMesh::halfedge(e), t = SurfaceMesh::twin(h);
  if (mesh.is_boundary(h) || mesh.is_boundary(t) || mesh.face(h) == mesh.face(t)) return false;
  const Halfedge a1 = mesh.next(h), a2 = mesh.next(a1), b1 = mesh.next(t), b2 = mesh.next(b1);
  const double e0 = lambda_length(mesh, cs, u, e);
  const double jk = lambda_length(mesh, cs, u, SurfaceMesh::edge(a1));
  const double ki = lambda_length(mesh, cs, u, SurfaceMesh::edge(a2));
  const double il = lambda_length(mesh, cs, u, SurfaceMesh::edge(b1));
  const double lj = lambda_length(mesh, cs, u, SurfaceMesh::edge(b2));
  if (cs.geometry == Geometry::euclidean) {
    const double c1 = (jk * jk + ki * ki - e0 * e0) / (jk * ki);
    const double c2 = (il * il + lj * lj - e0 * e0) / (il * lj);
    return c1 + c2 < -1e-12;
  }
  const double l_e = length_of_lambda(cs.geometry, e0);
  const Lengths3 f1 = {l_e, length_of_lambda(cs.geometry, ki), length_of_lambda(cs.geometry, jk)};
  const Lengths3 f2 = {l_e, length_of_lambda(cs.geometry, lj), length_of_lambda(cs.geometry, il)};
  // f1: corner 0 at k (opposite e), corner 1 at j (opposite ki), corner 2 at i (opposite jk).
  if (!is_valid_triangle(cs.geometry, f1) || !is_valid_triangle(cs.geometry, f2)) return false;
  const Angles3 t1 = triangle_angles(cs.geometry, f1), t2 = triangle_angles(cs.geometry, f2);
  return t1[0] + t2[0] > t1[1] + t1[2] + t2[1] + t2[2] + 1e-12;
}

// E2 edge weight contribution of one face: w = -B(i, j) with B = -(J D) the face's Hessian block,
// for the corners i, j at the ends of the face's halfedge h.
struct QuadGeometry {
  double l_ki, l_il, angle_i;  // two sides at i and the quad's full angle at i
  double angle_j;              // the quad's full angle at j
  double weight;               // w_ij over both faces
  bool valid = false;
};

// Lengths of the three edges of the face of h, ordered so that corner 0 is the tail of h,
// corner 1 its tip, corner 2 the third vertex (l[k] opposite corner k).
Lengths3 face_lengths(const SurfaceMesh& mesh, const ConformalStructure& cs,
                      const VertexData<double>& u, Halfedge h, std::array<EdgeLength, 3>& el,
                      bool& ok) {
  const Halfedge hs[3] = {h, mesh.next(h), mesh.next(mesh.next(h))};
  Lengths3 l{};
  ok = true;
  for (int k = 0; k < 3; ++k) {
    const Halfedge x = hs[k];  // opposite corner (k + 2) % 3
    const Vertex a = mesh.tail(x), b = mesh.tip(x);
    const Edge e = SurfaceMesh::edge(x);
    ok = ok && edge_length(cs.geometry, cs.eps[a], cs.eps[b], cs.eta[e], u[a], u[b], el[k]);
    l[(k + 2) % 3] = el[k].l;
  }
  return l;
}

QuadGeometry quad_geometry(const SurfaceMesh& mesh, const ConformalStructure& cs,
                           const VertexData<double>& u, Edge e) {
  QuadGeometry q;
  const Halfedge h = SurfaceMesh::halfedge(e), t = SurfaceMesh::twin(h);
  if (mesh.is_boundary(h) || mesh.is_boundary(t) || mesh.face(h) == mesh.face(t)) return q;
  double weight = 0, angle_i = 0, angle_j = 0;
  for (const Halfedge x : {h, t}) {
    std::array<EdgeLength, 3> el;
    bool ok = false;
    const Lengths3 l = face_lengths(mesh, cs, u, x, el, ok);
    if (!ok || !is_valid_triangle(cs.geometry, l)) return q;
    const Angles3 a = triangle_angles(cs.geometry, l);
    const Eigen::Matrix3d J = angle_length_jacobian(cs.geometry, l, a);
    // D(k, m) = d l_k / d u at corner m; edge k lies along halfedge (k + 1) % 3 of this frame.
    Eigen::Matrix3d D = Eigen::Matrix3d::Zero();
    for (int k = 0; k < 3; ++k) {
      const EdgeLength& x_el = el[(k + 1) % 3];
      D(k, (k + 1) % 3) = x_el.dl_dui;
      D(k, (k + 2) % 3) = x_el.dl_duj;
    }
    weight += (J * D)(0, 1);  // -B(0, 1) = (J D)(0, 1): corners 0, 1 are the edge's ends
    // Corner 0 is the tail of x: for h that is i, for t it is j.
    if (x == h) {
      angle_i += a[0];
      angle_j += a[1];
      q.l_ki = l[1];
    } else {
      angle_j += a[0];
      angle_i += a[1];
      q.l_il = l[0];
    }
  }
  q.angle_i = angle_i;
  q.angle_j = angle_j;
  q.weight = weight;
  q.valid = true;
  return q;
}

// Flips edges from a work queue (every edge first, then the four around each flip) while
// new_length(e), the flipped edge's length in the background geometry, is positive; its eta
// follows from eta_from_length. Each flipped edge is appended to *log when given.
template <class NewLength>
FlipResult flip_queue(SurfaceMesh& mesh, ConformalStructure& cs, const VertexData<double>& u,
                      int max_flips, std::vector<int>* log, NewLength new_length) {
  FlipResult result;
  std::vector<int> queue;
  std::vector<char> queued(static_cast<std::size_t>(mesh.num_edges()), 1);
  queue.reserve(static_cast<std::size_t>(mesh.num_edges()));
  for (Edge e : mesh.edges()) queue.push_back(e.idx);
  while (!queue.empty()) {
    const Edge e(queue.back());
    queue.pop_back();
    queued[e.idx] = 0;
    const double l_new = new_length(e);
    if (!(l_new > 0)) continue;
    if (result.flips >= max_flips) {
      result.complete = false;
      break;
    }
    const Halfedge h = SurfaceMesh::halfedge(e), t = SurfaceMesh::twin(h);
    const Edge around[4] = {
        SurfaceMesh::edge(mesh.next(h)), SurfaceMesh::edge(mesh.next(mesh.next(h))),
        SurfaceMesh::edge(mesh.next(t)), SurfaceMesh::edge(mesh.next(mesh.next(t)))};
    if (!mesh.flip(e)) continue;
    const Halfedge hn = SurfaceMesh::halfedge(e);
    const Vertex k = mesh.tail(hn), l = mesh.tip(hn);
    cs.eta[e] = eta_from_length(cs.geometry, cs.eps[k], cs.eps[l], u[k], u[l], l_new);
    ++result.flips;
    if (log) log->push_back(e.idx);
    for (Edge x : around) {
      if (!queued[x.idx]) {
        queued[x.idx] = 1;
        queue.push_back(x.idx);
      }
    }
  }
  return result;
}

// The side opposite angle t between sides a and b, by the cosine law of the geometry (the
// half-angle forms avoid cancellation when t is small).
double opposite_side(Geometry g, double a, double b, double t) {
  const double s2 = std::pow(std::sin(t / 2), 2);
  switch (g) {
    case Geometry::euclidean:
      return std::sqrt(std::max(0.0, (a - b) * (a - b) + 4 * a * b * s2));
    case Geometry::hyperbolic: {
      // cosh c = cosh(a - b) + 2 sinh a sinh b sin^2(t/2)
      const double half = std::pow(std::sinh((a - b) / 2), 2) + std::sinh(a) * std::sinh(b) * s2;
      return 2 * std::asinh(std::sqrt(std::max(0.0, half)));
    }
    case Geometry::spherical: {
      // cos c = cos(a - b) - 2 sin a sin b sin^2(t/2)
      const double half = std::pow(std::sin((a - b) / 2), 2) + std::sin(a) * std::sin(b) * s2;
      return 2 * std::asin(std::sqrt(std::clamp(half, 0.0, 1.0)));
    }
  }
  return 0;
}

}  // namespace

bool supports_power_delaunay_flips(const ConformalStructure& cs) {
  return std::any_of(cs.eps.raw().begin(), cs.eps.raw().end(), [](int e) { return e != 0; });
}

bool supports_delaunay_flips(const ConformalStructure& cs) {
  if (cs.geometry == Geometry::spherical) return false;
  return std::all_of(cs.eps.raw().begin(), cs.eps.raw().end(), [](int e) { return e == 0; });
}

FlipResult make_delaunay(SurfaceMesh& mesh, ConformalStructure& cs, const VertexData<double>& u,
                         int max_flips, std::vector<int>* log) {
  if (!supports_delaunay_flips(cs)) return {};
  return flip_queue(mesh, cs, u, max_flips, log, [&](Edge e) {
    if (!should_flip(mesh, cs, u, e)) return -1.0;
    const Halfedge h = SurfaceMesh::halfedge(e), t = SurfaceMesh::twin(h);
    const Halfedge a1 = mesh.next(h), a2 = mesh.next(a1), b1 = mesh.next(t), b2 = mesh.next(b1);
    auto L = [&](Halfedge x) { return lambda_length(mesh, cs, u, SurfaceMesh::edge(x)); };
    // Ptolemy on the quad (i, l, j, k): L_kl L_ij = L_il L_jk + L_lj L_ki.
    return length_of_lambda(cs.geometry,
                            (L(b1) * L(a1) + L(b2) * L(a2)) / lambda_length(mesh, cs, u, e));
  });
}

bool is_delaunay(const SurfaceMesh& mesh, const ConformalStructure& cs,
                 const VertexData<double>& u) {
  if (!supports_delaunay_flips(cs)) return true;
  std::atomic<bool> flip{false};
  tbb::parallel_for(
      tbb::blocked_range<int>(0, mesh.num_edges(), 4096), [&](const tbb::blocked_range<int>& r) {
        for (int e = r.begin(); e != r.end() && !flip.load(std::memory_order_relaxed); ++e)
          if (should_flip(mesh, cs, u, Edge(e))) flip = true;
      });
  return !flip;
}

FlipResult make_power_delaunay(SurfaceMesh& mesh, ConformalStructure& cs,
                               const VertexData<double>& u, int max_flips, std::vector<int>* log) {
  if (!supports_power_delaunay_flips(cs)) return {};
  return flip_queue(mesh, cs, u, max_flips, log, [&](Edge e) {
    const QuadGeometry q = quad_geometry(mesh, cs, u, e);
    if (!q.valid || q.weight >= -1e-12 || q.angle_i >= std::numbers::pi - 1e-9 ||
        q.angle_j >= std::numbers::pi - 1e-9)
      return -1.0;
    // The other diagonal of the unfolded quad, by the cosine law at i.
    return opposite_side(cs.geometry, q.l_ki, q.l_il, q.angle_i);
  });
}

}  // namespace ricci
