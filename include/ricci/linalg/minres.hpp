// Preconditioned MINRES (Paige and Saunders, "Solution of sparse indefinite systems of linear
// equations", SIAM J. Numer. Anal. 12, 1975) for A x = b with A symmetric, possibly indefinite,
// and a symmetric positive definite preconditioner M, given only y = A x and z = M^-1 r. The
// iterates minimize ||b - A x||_{M^-1} over the Krylov space of M^-1 A. In the spherical Ricci
// flow A is the S2 Hessian (one negative direction, the global scale, and three near-null Mobius
// directions) and M the Cholesky factorization of A + 4 D (D: vertex areas), which is positive
// definite near the uniformization: M^-1 A then has its spectrum in about [-1, 1] and clusters.
//
// Lanczos on M^-1 A: beta_1 v_1 = M^-1 b (M-orthonormal), alpha_k = v_k . A v_k; the tridiagonal
// system is reduced by Givens rotations (c_k, s_k), and x_k = x_{k-1} + phi_k w_k with
//   w_k = (v_k - eps_k w_{k-2} - delta_k w_{k-1}) / gamma_k,  phi_k = c_k phibar_{k-1},
//   phibar_k = s_k phibar_{k-1} = ||b - A x_k||_{M^-1}.
// Stops when max |b - A x| <= tolerance (checked on the true residual each time the estimate
// phibar, scaled to an infinity norm, is within 10 times of it: a heuristic, not a bound), after
// max_iterations, at a breakdown (beta = 0: the Krylov space is exhausted), or when M is found
// not positive definite. `residual` is then the true max |b - A x| of the returned x.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "ricci/linalg/conjugate_gradients.hpp"  // CgResult

namespace ricci {

template <class Multiply, class Precondition>
CgResult preconditioned_minres(Multiply&& multiply, Precondition&& precondition,
                               const Eigen::VectorXd& b, double tolerance, int max_iterations,
                               Eigen::VectorXd& x) {
  CgResult out;
  const Eigen::Index n = b.size();
  x.setZero(n);
  out.residual = n ? b.lpNorm<Eigen::Infinity>() : 0.0;
  if (out.residual <= tolerance) {
    out.converged = true;
    return out;
  }
  Eigen::VectorXd r1 = b, r2 = b, y = precondition(b), v(n), w = Eigen::VectorXd::Zero(n), w1(n),
                  w2 = Eigen::VectorXd::Zero(n), Ax(n);
  ++out.iterations;
  double beta = r1.dot(y);
  if (!(beta > 0)) return out;
  beta = std::sqrt(beta);
  const double beta1 = beta, b_inf = out.residual;
  double oldb = 0, dbar = 0, epsln = 0, phibar = beta1, cs = -1, sn = 0;
  for (int k = 1;; ++k) {
    v = y / beta;
    multiply(v, y);
    if (k >= 2) y -= (beta / oldb) * r1;
    const double alpha = v.dot(y);
    y -= (alpha / beta) * r2;
    r1 = r2;
    r2 = y;
    if (out.iterations >= max_iterations) break;
    y = precondition(r2);
    ++out.iterations;
    oldb = beta;
    const double bb = r2.dot(y);
    if (!(bb >= 0)) break;  // M is not positive definite (or NaN)
    beta = std::sqrt(bb);
    const double oldeps = epsln;
    const double delta = cs * dbar + sn * alpha;
    const double gbar = sn * dbar - cs * alpha;
    epsln = sn * beta;
    dbar = -cs * beta;
    const double gamma = std::max(std::hypot(gbar, beta), 1e-300);
    cs = gbar / gamma;
    sn = beta / gamma;
    const double phi = cs * phibar;
    phibar = sn * phibar;
    w1 = w2;
    w2 = w;
    w = (v - oldeps * w1 - delta * w2) / gamma;
    x += phi * w;
    // phibar bounds the residual in the M^-1 norm; the true residual is checked once the
    // estimate, scaled to an infinity norm, is below the tolerance.
    if (phibar / beta1 * b_inf <= 10 * tolerance || !(beta > 1e-14 * beta1)) {
      multiply(x, Ax);
      out.residual = (b - Ax).lpNorm<Eigen::Infinity>();
      if (out.residual <= tolerance) {
        out.converged = true;
        return out;
      }
      // The Krylov space is exhausted (beta = 0): x is as good as MINRES makes it.
      if (!(beta > 1e-14 * beta1)) return out;
    }
  }
  multiply(x, Ax);
  out.residual = (b - Ax).lpNorm<Eigen::Infinity>();
  return out;
}

}  // namespace ricci
