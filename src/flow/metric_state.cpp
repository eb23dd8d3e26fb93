#include "ricci/flow/metric_state.hpp"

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
  MetricState s;
  s.edge = EdgeData<EdgeMetric>(static_cast<std::size_t>(mesh.num_edges()));
  s.angle = CornerData<double>(static_cast<std::size_t>(mesh.num_corners()), 0.0);
  s.curvature = VertexData<double>(static_cast<std::size_t>(mesh.num_vertices()), 0.0);
  for (Edge e : mesh.edges()) {
    const Halfedge h = SurfaceMesh::halfedge(e);
    const Vertex i = mesh.tail(h), j = mesh.tip(h);
    EdgeLength el;
    if (!edge_length(cs.geometry, cs.eps[i], cs.eps[j], cs.eta[e], u[i], u[j], el)) {
      s.invalid_edges.push_back(e.idx);
      continue;
    }
    // A loop edge (i == j after flips) depends on u_i through both ends.
    s.edge[e] = {el.l, el.dl_dui, el.dl_duj};
  }
  if (!s.invalid_edges.empty()) return s;

  constexpr double two_pi = 2 * std::numbers::pi;
  for (Vertex v : mesh.vertices())
    if (!mesh.is_isolated(v)) s.curvature[v] = mesh.is_boundary(v) ? std::numbers::pi : two_pi;
  for (Face f : mesh.faces()) {
    const FaceFrame fr = face_frame(mesh, f, s.edge);
    if (!is_valid_triangle(cs.geometry, fr.l)) s.invalid_faces.push_back(f.idx);
    const Angles3 t = triangle_angles(cs.geometry, fr.l);
    for (int k = 0; k < 3; ++k) {
      s.angle[mesh.corner(fr.h[k])] = t[k];
      s.curvature[mesh.tail(fr.h[k])] -= t[k];
    }
    s.area += triangle_area(cs.geometry, fr.l);
  }
  return s;
}

double gauss_bonnet_error(const SurfaceMesh& mesh, const VertexData<double>& curvature, double area,
                          Geometry geometry) {
  double sum = 0;
  for (double k : curvature.raw()) sum += k;
  return sum + curvature_sign(geometry) * area - 2 * std::numbers::pi * mesh.euler_characteristic();
}

Eigen::SparseMatrix<double> curvature_hessian(const SurfaceMesh& mesh, const MetricState& state,
                                              Geometry geometry) {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(9 * static_cast<std::size_t>(mesh.num_faces()));
  for (Face f : mesh.faces()) {
    const FaceFrame fr = face_frame(mesh, f, state.edge);
    Angles3 t;
    std::array<int, 3> v;
    for (int k = 0; k < 3; ++k) {
      t[k] = state.angle[mesh.corner(fr.h[k])];
      v[k] = mesh.tail(fr.h[k]).idx;
    }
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
    const Eigen::Matrix3d dtheta_du = J * D;
    for (int i = 0; i < 3; ++i)
      for (int m = 0; m < 3; ++m) triplets.emplace_back(v[i], v[m], -dtheta_du(i, m));
  }
  Eigen::SparseMatrix<double> H(mesh.num_vertices(), mesh.num_vertices());
  H.setFromTriplets(triplets.begin(), triplets.end());
  return H;
}

}  // namespace ricci
