// The metric of a conformal structure at conformal factors u: edge lengths (with their
// derivatives where the scheme has circles), corner angles, vertex curvatures, total area; and the
// Hessian H = dK/du of the Ricci energy, assembled face by face by the chain rule
//   dK_i/du_m = - sum over faces f at i of sum_k (d theta_i^f / d l_k) (d l_k / d u_m)
// from the derivative cosine law (triangle.hpp) and the length derivatives
// (conformal_structure.hpp). H is symmetric (it is the Hessian of the Ricci energy; Zhang et al.
// 2014, Theorem 3) and, in E2 and H2, positive semidefinite where the metric is valid. In E2 with
// the Yamabe scheme it is the cotangent Laplacian with weights (cot a + cot b) / 2.
//
// Curvature: K_i = 2 pi - sum of angles at interior vertices, pi - sum at boundary vertices, 0 at
// vertices without faces. Gauss-Bonnet: sum K_i + e * area = 2 pi chi (e = curvature_sign).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <array>
#include <vector>

#include "ricci/flow/conformal_structure.hpp"

namespace ricci {

struct MetricState {
  EdgeData<double> length;  // l_e
  // d l_e / d u at the tail and the tip of halfedge 2e, stored only when some vertex has eps != 0
  // (circle packings, virtual radii, mixed). Under vertex scaling (every eps_i = 0: Yamabe) the
  // two are equal and a function of l alone, vertex_scaling_length_derivative(geometry, l) = l/2
  // (E2), tanh(l/2) (H2), tan(l/2) (S2), computed where the Hessian needs them, to the bit what
  // edge_length() gives: the vector is then empty, 16 bytes per edge less (24 MB at 1M faces).
  EdgeData<std::array<double, 2>> length_derivative;
  CornerData<double> angle;  // angle at corner 3f + k
  VertexData<double> curvature;
  double area = 0;                 // total area in the background geometry
  std::vector<int> invalid_edges;  // no real length (see edge_length)
  std::vector<int> invalid_faces;  // lengths violate the triangle inequality (or S2 perimeter)
  bool valid() const { return invalid_edges.empty() && invalid_faces.empty(); }
};

// O(F). Never throws for an invalid metric: it is reported in invalid_edges / invalid_faces, and
// angles there follow Luo's extension (triangle_angles); where an edge has no real length, only
// invalid_edges is meaningful. Edges, faces and vertices are evaluated in parallel; the result
// does not depend on the thread count (the area is a deterministic reduction, each curvature a
// sum around its vertex in orbit order).
MetricState evaluate_metric(const SurfaceMesh& mesh, const ConformalStructure& cs,
                            const VertexData<double>& u);
// The same into `out`, reusing its storage where it has some: a flow's line search evaluates
// every trial into one state (at 1M faces a state is about 64 MB; pages the host has taken back
// cost more to fault in than the evaluation itself).
void evaluate_metric(const SurfaceMesh& mesh, const ConformalStructure& cs,
                     const VertexData<double>& u, MetricState& out);

// sum_i K_i + e * area - 2 pi chi (e = curvature_sign): zero up to rounding for a valid metric,
// since the areas come from formulas independent of the angles (triangle.hpp).
double gauss_bonnet_error(const SurfaceMesh& mesh, const VertexData<double>& curvature, double area,
                          Geometry geometry);

// Face f's part of H: block(i, m) = dK_{v_i} / du_{v_m} for the corners i, m of f, where corner k
// is the tail of h[k] (h[0] = mesh.halfedge(f), h[k + 1] = next(h[k])).
struct FaceHessianBlock {
  std::array<Halfedge, 3> h;
  Eigen::Matrix3d block;
};
FaceHessianBlock curvature_hessian_block(const SurfaceMesh& mesh, const MetricState& state,
                                         Geometry geometry, Face f);

// H = dK/du, V x V, for a valid state: the sum of the face blocks. O(F).
Eigen::SparseMatrix<double> curvature_hessian(const SurfaceMesh& mesh, const MetricState& state,
                                              Geometry geometry);

}  // namespace ricci
