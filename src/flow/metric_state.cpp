#include "ricci/flow/metric_state.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <atomic>
#include <functional>
#include <numbers>

namespace ricci {
namespace {

// The three lengths of face f, l[k] opposite corner k, and the halfedge of each corner.
struct FaceFrame {
  std::array<Halfedge, 3> h;  // h[k]: interior halfedge leaving corner k
  Lengths3 l;
};

FaceFrame face_frame(const SurfaceMesh& mesh, Face f, const EdgeData<double>& length) {
  FaceFrame fr;
  fr.h[0] = mesh.halfedge(f);
  fr.h[1] = mesh.next(fr.h[0]);
  fr.h[2] = mesh.next(fr.h[1]);
  for (int k = 0; k < 3; ++k) fr.l[k] = length[SurfaceMesh::edge(fr.h[(k + 1) % 3])];
  return fr;
}

}  // namespace

MetricState evaluate_metric(const SurfaceMesh& mesh, const ConformalStructure& cs,
                            const VertexData<double>& u) {
  MetricState s;
  evaluate_metric(mesh, cs, u, s);
  return s;
}

void evaluate_metric(const SurfaceMesh& mesh, const ConformalStructure& cs,
                     const VertexData<double>& u, MetricState& s) {
  s.length.raw().resize(static_cast<std::size_t>(mesh.num_edges()));
  // Vertex scaling everywhere: the derivatives follow from the lengths (see the header).
  const bool circles =
      std::any_of(cs.eps.raw().begin(), cs.eps.raw().end(), [](int e) { return e != 0; });
  if (circles)
    s.length_derivative.raw().resize(static_cast<std::size_t>(mesh.num_edges()));
  else
    std::vector<std::array<double, 2>>().swap(s.length_derivative.raw());
  s.angle.raw().resize(static_cast<std::size_t>(mesh.num_corners()));
  s.curvature.raw().resize(static_cast<std::size_t>(mesh.num_vertices()));
  s.area = 0;
  s.invalid_edges.clear();
  s.invalid_faces.clear();
  auto length = [&](Edge e, EdgeLength& el) {
    const Halfedge h = SurfaceMesh::halfedge(e);
    const Vertex i = mesh.tail(h), j = mesh.tip(h);
    return edge_length(cs.geometry, cs.eps[i], cs.eps[j], cs.eta[e], u[i], u[j], el);
  };
  std::atomic<bool> any_bad{false};
  tbb::parallel_for(tbb::blocked_range<int>(0, mesh.num_edges(), 4096),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int idx = r.begin(); idx != r.end(); ++idx) {
                        if (!circles) {  // vertex scaling: the length alone (same bits)
                          const Halfedge h = SurfaceMesh::halfedge(Edge(idx));
                          if (!vertex_scaling_edge_length(cs.geometry, cs.eta[Edge(idx)],
                                                          u[mesh.tail(h)], u[mesh.tip(h)],
                                                          s.length[Edge(idx)]))
                            any_bad.store(true, std::memory_order_relaxed);
                          continue;
                        }
                        EdgeLength el;
                        if (!length(Edge(idx), el)) {
                          any_bad.store(true, std::memory_order_relaxed);
                          continue;
                        }
                        // A loop edge (i == j after flips) depends on u_i through both ends.
                        s.length[Edge(idx)] = el.l;
                        s.length_derivative[Edge(idx)] = {el.dl_dui, el.dl_duj};
                      }
                    });
  if (any_bad) {  // rare: listed in a second, serial pass
    for (Edge e : mesh.edges()) {
      EdgeLength el;
      if (!length(e, el)) s.invalid_edges.push_back(e.idx);
    }
    return;
  }

  // Angles per face; the area as a reduction whose split does not depend on the thread count.
  any_bad = false;
  s.area = tbb::parallel_deterministic_reduce(
      tbb::blocked_range<int>(0, mesh.num_faces(), 2048), 0.0,
      [&](const tbb::blocked_range<int>& r, double sum) {
        for (int idx = r.begin(); idx != r.end(); ++idx) {
          const FaceFrame fr = face_frame(mesh, Face(idx), s.length);
          const TriangleMetric t = triangle_metric(cs.geometry, fr.l);
          if (!t.valid) any_bad.store(true, std::memory_order_relaxed);
          for (int k = 0; k < 3; ++k) s.angle[mesh.corner(fr.h[k])] = t.angle[k];
          sum += t.area;
        }
        return sum;
      },
      std::plus<double>());
  if (any_bad)
    for (Face f : mesh.faces())
      if (!is_valid_triangle(cs.geometry, face_frame(mesh, f, s.length).l))
        s.invalid_faces.push_back(f.idx);

  // K_v = 2 pi (pi on the boundary) minus the angles at v, summed around v.
  constexpr double two_pi = 2 * std::numbers::pi;
  tbb::parallel_for(tbb::blocked_range<int>(0, mesh.num_vertices(), 4096),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int idx = r.begin(); idx != r.end(); ++idx) {
                        const Vertex v(idx);
                        if (mesh.is_isolated(v)) {
                          s.curvature[v] = 0;
                          continue;
                        }
                        double k = mesh.is_boundary(v) ? std::numbers::pi : two_pi;
                        mesh.for_each_outgoing(v, [&](Halfedge h) {
                          if (!mesh.is_boundary(h)) k -= s.angle[mesh.corner(h)];
                        });
                        s.curvature[v] = k;
                      }
                    });
}

double gauss_bonnet_error(const SurfaceMesh& mesh, const VertexData<double>& curvature, double area,
                          Geometry geometry) {
  double sum = 0;
  for (double k : curvature.raw()) sum += k;
  return sum + curvature_sign(geometry) * area - 2 * std::numbers::pi * mesh.euler_characteristic();
}

FaceHessianBlock curvature_hessian_block(const SurfaceMesh& mesh, const MetricState& state,
                                         Geometry geometry, Face f) {
  const FaceFrame fr = face_frame(mesh, f, state.length);
  Angles3 t;
  for (int k = 0; k < 3; ++k) t[k] = state.angle[mesh.corner(fr.h[k])];
  const Eigen::Matrix3d J = angle_length_jacobian(geometry, fr.l, t);
  // D(k, m) = d l_k / d u at corner m. Edge k runs between corners k+1 and k+2, along h[k+1].
  Eigen::Matrix3d D = Eigen::Matrix3d::Zero();
  const bool circles = state.length_derivative.size() != 0;
  for (int k = 0; k < 3; ++k) {
    const Halfedge h = fr.h[(k + 1) % 3];
    if (!circles) {  // vertex scaling: the same at both ends
      D(k, (k + 1) % 3) = D(k, (k + 2) % 3) = vertex_scaling_length_derivative(geometry, fr.l[k]);
      continue;
    }
    const std::array<double, 2>& d = state.length_derivative[SurfaceMesh::edge(h)];
    const bool forward = (h.idx & 1) == 0;  // h is halfedge 2e: its tail is the edge's tail
    D(k, (k + 1) % 3) = forward ? d[0] : d[1];
    D(k, (k + 2) % 3) = forward ? d[1] : d[0];
  }
  return {fr.h, -(J * D)};
}

Eigen::SparseMatrix<double> curvature_hessian(const SurfaceMesh& mesh, const MetricState& state,
                                              Geometry geometry) {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(9 * static_cast<std::size_t>(mesh.num_faces()));
  for (Face f : mesh.faces()) {
    const FaceHessianBlock b = curvature_hessian_block(mesh, state, geometry, f);
    for (int i = 0; i < 3; ++i)
      for (int m = 0; m < 3; ++m)
        triplets.emplace_back(mesh.tail(b.h[i]).idx, mesh.tail(b.h[m]).idx, b.block(i, m));
  }
  Eigen::SparseMatrix<double> H(mesh.num_vertices(), mesh.num_vertices());
  H.setFromTriplets(triplets.begin(), triplets.end());
  return H;
}

}  // namespace ricci
