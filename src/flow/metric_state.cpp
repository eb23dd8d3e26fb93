#include "ricci/flow/metric_state.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <numbers>

namespace ricci {
namespace {

// The three lengths of face f, l[k] opposite corner k, and the halfedge of each corner.
struct FaceFrame {
  std::array<Halfedge, 3> h;  // h[k]: interior halfedge leaving corner k
  Lengths3 l;
};

FaceFrame face_frame(const SurfaceMesh& mesh, Face f, const EdgeData<EdgeMetric>& edge) {
  FaceFrame fr;
  fr.h[0] = mesh.halfedge(f);
  fr.h[1] = mesh.next(fr.h[0]);
  fr.h[2] = mesh.next(fr.h[1]);
  for (int k = 0; k < 3; ++k) fr.l[k] = edge[SurfaceMesh::edge(fr.h[(k + 1) % 3])].l;
  return fr;
}

}  // namespace

MetricState evaluate_metric(const SurfaceMesh& mesh, const ConformalStructure& cs,
                            const VertexData<double>& u) {
  // Edges and faces in parallel; the sums (curvatures, area) then in face order, so the result
  // does not depend on the thread count.
  MetricState s;
  const auto num_edges = static_cast<std::size_t>(mesh.num_edges());
  const auto num_faces = static_cast<std::size_t>(mesh.num_faces());
  s.edge = EdgeData<EdgeMetric>(num_edges);
  s.angle = CornerData<double>(static_cast<std::size_t>(mesh.num_corners()), 0.0);
  s.curvature = VertexData<double>(static_cast<std::size_t>(mesh.num_vertices()), 0.0);
  std::vector<char> bad(std::max(num_edges, num_faces), 0);
  std::atomic<bool> any_bad{false};
  tbb::parallel_for(
      tbb::blocked_range<int>(0, mesh.num_edges(), 4096), [&](const tbb::blocked_range<int>& r) {
        for (int idx = r.begin(); idx != r.end(); ++idx) {
          const Edge e(idx);
          const Halfedge h = SurfaceMesh::halfedge(e);
          const Vertex i = mesh.tail(h), j = mesh.tip(h);
          EdgeLength el;
          if (!edge_length(cs.geometry, cs.eps[i], cs.eps[j], cs.eta[e], u[i], u[j], el)) {
            bad[static_cast<std::size_t>(idx)] = 1;
            any_bad = true;
            continue;
          }
          // A loop edge (i == j after flips) depends on u_i through both ends.
          s.edge[e] = {el.l, el.dl_dui, el.dl_duj};
        }
      });
  if (any_bad) {
    for (std::size_t e = 0; e < num_edges; ++e)
      if (bad[e]) s.invalid_edges.push_back(static_cast<int>(e));
    return s;
  }

  std::vector<double> area(num_faces, 0.0);
  tbb::parallel_for(tbb::blocked_range<int>(0, mesh.num_faces(), 2048),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int idx = r.begin(); idx != r.end(); ++idx) {
                        const FaceFrame fr = face_frame(mesh, Face(idx), s.edge);
                        if (!is_valid_triangle(cs.geometry, fr.l)) {
                          bad[static_cast<std::size_t>(idx)] = 1;
                          any_bad = true;
                        }
                        const Angles3 t = triangle_angles(cs.geometry, fr.l);
                        for (int k = 0; k < 3; ++k) s.angle[mesh.corner(fr.h[k])] = t[k];
                        area[static_cast<std::size_t>(idx)] = triangle_area(cs.geometry, fr.l);
                      }
                    });
  constexpr double two_pi = 2 * std::numbers::pi;
  for (Vertex v : mesh.vertices())
    if (!mesh.is_isolated(v)) s.curvature[v] = mesh.is_boundary(v) ? std::numbers::pi : two_pi;
  for (Face f : mesh.faces()) {
    const Halfedge h0 = mesh.halfedge(f), h1 = mesh.next(h0), h2 = mesh.next(h1);
    for (const Halfedge h : {h0, h1, h2}) s.curvature[mesh.tail(h)] -= s.angle[mesh.corner(h)];
    if (any_bad && bad[static_cast<std::size_t>(f.idx)]) s.invalid_faces.push_back(f.idx);
    s.area += area[static_cast<std::size_t>(f.idx)];
  }
  return s;
}

double gauss_bonnet_error(const SurfaceMesh& mesh, const VertexData<double>& curvature, double area,
                          Geometry geometry) {
  double sum = 0;
  for (double k : curvature.raw()) sum += k;
  return sum + curvature_sign(geometry) * area - 2 * std::numbers::pi * mesh.euler_characteristic();
}

FaceHessianBlock curvature_hessian_block(const SurfaceMesh& mesh, const MetricState& state,
                                         Geometry geometry, Face f) {
  const FaceFrame fr = face_frame(mesh, f, state.edge);
  Angles3 t;
  for (int k = 0; k < 3; ++k) t[k] = state.angle[mesh.corner(fr.h[k])];
  const Eigen::Matrix3d J = angle_length_jacobian(geometry, fr.l, t);
  // D(k, m) = d l_k / d u at corner m. Edge k runs between corners k+1 and k+2, along h[k+1].
  Eigen::Matrix3d D = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 3; ++k) {
    const Halfedge h = fr.h[(k + 1) % 3];
    const EdgeMetric& em = state.edge[SurfaceMesh::edge(h)];
    const bool forward = (h.idx & 1) == 0;  // h is halfedge 2e: its tail is the edge's tail
    D(k, (k + 1) % 3) = forward ? em.dl_dtail : em.dl_dtip;
    D(k, (k + 2) % 3) = forward ? em.dl_dtip : em.dl_dtail;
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
