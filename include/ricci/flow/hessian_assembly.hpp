// The Newton system's matrix without triplets: the lower triangle of H = dK/du restricted to the
// unknowns, in compressed columns whose pattern is built once per triangulation and whose values
// are refilled in place at every Newton step (no allocation, faces in parallel).
//
// Entries (metric_state.hpp): face f with corners k = 0, 1, 2 at vertices v_k contributes
//     B_f(i, m) = dK_{v_i} / du_{v_m} = - sum_k (d theta_i / d l_k)(d l_k / d u_{v_m})
// to H(v_i, v_m); H is their sum over faces. The lower triangle (row >= column, in the unknowns'
// numbering row_of[v]) holds every entry CHOLMOD reads; a vertex pair joined by several edges
// (possible after intrinsic flips) shares one entry, and a loop edge's two ends add to the
// diagonal, exactly as summing the full matrix would.
//
// Euclidean vertex scaling (l_ij = l0_ij e^{(u_i + u_j)/2}, no circles) on a triangulation
// without loops or multi-edges between unknowns takes a shorter path: there
// B_f(i, m) = -cot(theta_k) / 2 for the third corner k, and B_f(i, i) = (cot theta_j +
// cot theta_k) / 2, so H is the cotangent Laplacian (Pinkall-Polthier; Springborn, Schroeder and
// Pinkall 2008, "Conformal equivalence of triangle meshes", the Hessian of their energy):
//     H(i, j) = -w_ij, H(i, i) = sum_j w_ij, w_ij = (cot alpha_ij + cot beta_ij) / 2,
// alpha, beta the angles opposite edge ij (one for a boundary edge), the sum over all edges at i
// (also those to held vertices). The cotangents come from the lengths by the half-angle law
// (euclidean_cotangent: no trigonometric call, and more accurate on slivers than sin and cos of
// the angles). The edges' entries are written in parallel, one edge each, then each diagonal
// from its vertex's edges in their order around it: no scatter, and the bits do not depend on the
// thread count. 1M-face disk: 0.094 -> 0.042 s per fill.
//
// multiply() applies the symmetric H (from its lower triangle) to a vector: the Krylov solver of
// ricci_flow.cpp needs only that and an earlier factorization.
#pragma once

#include <Eigen/SparseCore>
#include <vector>

#include "ricci/flow/metric_state.hpp"

namespace ricci {

class HessianAssembler {
 public:
  // Pattern of the triangulation `mesh` for the unknowns row_of[v] >= 0 (rows 0 .. unknowns-1).
  HessianAssembler(const SurfaceMesh& mesh, const std::vector<int>& row_of, int unknowns);

  // Values of H for `state` (a valid metric on the same triangulation), in place. O(F).
  void fill(const SurfaceMesh& mesh, const MetricState& state, Geometry geometry);

  // Whether fill() takes the cotangent-Laplacian path for Euclidean vertex scaling (see above):
  // no loop edge, and no two edges joining the same pair of unknowns.
  bool cotangent_path(const MetricState& state, Geometry geometry) const {
    return simple_ && geometry == Geometry::euclidean && state.length_derivative.size() == 0;
  }

  // Row >= column entries, compressed, rows sorted in each column (diagonal first).
  const Eigen::SparseMatrix<double>& lower() const { return lower_; }
  // y = H x with the symmetric H. O(nonzeros).
  void multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;

 private:
  void fill_cotangent(const SurfaceMesh& mesh, const MetricState& state);

  Eigen::SparseMatrix<double> lower_;
  std::vector<int> row_of_;
  std::vector<int> edge_slot_;  // value index of each edge's below-diagonal entry, or -1
  bool simple_ = false;         // no loop, each below-diagonal entry from one edge
  std::vector<double>
      blocks_;  // 9 per face of a chunk of 2^15: B_f, filled in parallel, then summed
};

}  // namespace ricci
