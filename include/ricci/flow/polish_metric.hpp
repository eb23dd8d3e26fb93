// Polishing a converged hyperbolic (or, for the flow's fallback, Euclidean) vertex-scaling metric
// in long double.
//
// In double precision the flow stops near max |K - Kbar| = 1e-13 on meshes with needles: the
// lengths' rounding, amplified by the angles' condition, is that large. Quantities that integrate
// the metric along long paths (the holonomies of the Fuchsian generators, whose relation
// amplifies every defect by the square of the matrices' size) need more. Here the conformal
// factors are refined by Newton steps whose residual is evaluated in long double:
//     l_ij = 2 asinh( sqrt(2 eta_ij e^(u_i + u_j)) )     (vertex scaling, eps = 0: DESIGN.md s. 2)
//     theta_i^jk by the half-angle law tan^2(theta / 2) = sinh(s-b) sinh(s-c) / (sinh s sinh(s-a))
//     K_i = 2 pi - sum theta (pi - sum on the boundary)
//     u <- u + H^-1 (Kbar - K),   H = dK/du from the double state (assembled here, or the
//                                  flow's own, FlowResult::hessian), factorized once, or, given
//                                  the flow's last factorization P (FlowResult::factorization),
//                                  solved by conjugate gradients preconditioned with P to a
//                                  relative residual of 1e-7 (P is an earlier Newton step's
//                                  Hessian: no analysis and no factorization here; a fresh
//                                  factorization when 40 iterations do not get there)
// (a simplified Newton method: the exact Jacobian of the double solution; it converges linearly
// with a rate of about the Jacobian's relative error, 1e-13). Steps continue while the largest
// residual decreases, at most max_steps, and in long double only until it is below 8 eps 2 pi
// (the rounding of an angle sum: one step from a converged double metric gets there). The
// residual is evaluated in parallel (TBB), vertex by vertex, in a fixed order: its half angles
// from the addition theorems of sinh and cosh (no transcendental function per face where the
// edges are short), summed as the argument of a product (one arctangent per vertex; see
// polish_metric.cpp).
#pragma once

#include <memory>

#include "ricci/flow/conformal_structure.hpp"
#include "ricci/flow/targets.hpp"
#include "ricci/mesh/surface_mesh.hpp"

namespace ricci {

class HessianAssembler;
class SparseCholesky;

// A factorization to precondition the polish's solves with: FlowResult::factorization and
// FlowResult::factorization_rows of the flow that produced u. Used only when the rows number
// the polish's own vertices (every referenced vertex that moves), in any order; ignored
// otherwise.
struct PolishPreconditioner {
  const SparseCholesky* factor = nullptr;
  const std::vector<int>* rows = nullptr;
  // FlowResult::hessian (moved in): the double Hessian at u on the same rows, taken for the first
  // step's conjugate gradients instead of assembling it again (the pattern and a metric
  // evaluation: 0.3 s at 1.57M faces), and let go after that solve, as an assembled one would be
  // (where this is its last owner it is freed before the trial's long-double lengths are made).
  // May be null.
  std::shared_ptr<const HessianAssembler> hessian;
};

struct PolishedMetric {
  EdgeData<long double> lengths;
  std::vector<long double> u;
  long double initial_error = 0;  // max |K - Kbar| at the given u, evaluated in long double
  long double max_error = 0;      // after polishing
  int steps = 0;
  int krylov_iterations = 0;  // conjugate-gradient iterations (0: solved by a factorization)
};

// Precondition: cs is a hyperbolic vertex-scaling (Yamabe) structure on mesh and u a valid
// metric near convergence; target_curvature has one entry per vertex (unreferenced vertices are
// ignored). Throws InvalidInput otherwise. No vertex is held fixed.
PolishedMetric polish_hyperbolic_metric(const SurfaceMesh& mesh, const ConformalStructure& cs,
                                        const VertexData<double>& u,
                                        const VertexData<double>& target_curvature,
                                        int max_steps = 8,
                                        PolishPreconditioner preconditioner = {});

// The same in E2 (vertex scaling: l_ij = sqrt(2 eta_ij e^(u_i + u_j)), the Euclidean half-angle
// law tan^2(theta / 2) = (s-b)(s-c) / (s (s-a))), for the flow's fallback where double precision
// runs out: fixed vertices (targets.fixed) and held_vertex (the gauge, -1 for none) keep their u;
// the residual is measured at the free vertices and the held one (which carries what the targets'
// Gauss-Bonnet rounding leaves), not at fixed ones. Throws InvalidInput for a structure that is not
// E2 vertex scaling or targets of the wrong size.
PolishedMetric polish_euclidean_metric(const SurfaceMesh& mesh, const ConformalStructure& cs,
                                       const VertexData<double>& u, const CurvatureTargets& targets,
                                       int held_vertex, int max_steps = 12,
                                       PolishPreconditioner preconditioner = {});

}  // namespace ricci
