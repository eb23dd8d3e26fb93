// The Ricci energy of Euclidean vertex scaling in closed form (Bobenko, Pinkall, Springborn,
// "Discrete conformal maps and ideal hyperbolic polyhedra", Geom. Topol. 2015, section 4):
// with lambda_ij = 2 log l_ij (l the current lengths, so lambda depends on u through
// l_ij = e^((u_i + u_j)/2) l0_ij) and, per face with angles a_k opposite lambda_k,
//   f(lambda_1, lambda_2, lambda_3) = (a_1 lambda_1 + a_2 lambda_2 + a_3 lambda_3) / 2
//                                     + L(a_1) + L(a_2) + L(a_3),
// L Milnor's Lobachevsky function L(x) = -int_0^x log|2 sin t| dt = Cl_2(2x) / 2,
//   E(u) = sum_f 2 f(lambda_f) - pi sum_e lambda_e + sum_i (2 pi - Kbar_i) u_i.
// Its gradient is K - Kbar and its Hessian dK/du (metric_state.hpp); it is convex, and with Luo's
// extension of the angles (triangle_angles) C^1 and convex on all of R^V. Defined up to a constant.
#pragma once

#include "ricci/flow/conformal_structure.hpp"

namespace ricci {

// Milnor's Lobachevsky function, for any real x (pi-periodic, odd); absolute error ~1e-15.
double lobachevsky(double x);

// E(u) above for a vertex-scaling structure (every eps = 0) in E2 on `mesh`, with target
// curvatures `target` (per vertex). Throws InvalidInput for another scheme or geometry.
double euclidean_yamabe_energy(const SurfaceMesh& mesh, const ConformalStructure& cs,
                               const VertexData<double>& u, const VertexData<double>& target);

}  // namespace ricci
