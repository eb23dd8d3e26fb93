// Preconditioned conjugate gradients (Hestenes-Stiefel 1952; Saad, "Iterative methods for sparse
// linear systems", algorithm 9.1) for A x = b with A symmetric positive definite, given only
// y = A x and z = M^-1 r. In the Ricci flow, M is the Cholesky factorization of an earlier Newton
// step's Hessian: M^-1 A is then close to the identity and a few iterations give the Newton step
// to the accuracy an inexact Newton method needs (Dembo-Eisenstat-Steihaug 1982).
//
//   x_0 = 0, r_0 = b, z_0 = M^-1 r_0, p_0 = z_0;
//   alpha_k = (r_k . z_k) / (p_k . A p_k),
//   x_{k+1} = x_k + alpha_k p_k,  r_{k+1} = r_k - alpha_k A p_k,  z_{k+1} = M^-1 r_{k+1},
//   beta_k = (r_{k+1} . z_{k+1}) / (r_k . z_k),  p_{k+1} = z_{k+1} + beta_k p_k.
//
// Stops when max |r_k| <= tolerance (converged) or after max_iterations applications of M^-1, or
// when p . A p <= 0 (A is not positive definite along p; not converged).
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace ricci {

struct CgResult {
  int iterations = 0;   // applications of the preconditioner
  double residual = 0;  // max |b - A x| (recursively updated)
  bool converged = false;
};

template <class Multiply, class Precondition>
CgResult preconditioned_cg(Multiply&& multiply, Precondition&& precondition,
                           const Eigen::VectorXd& b, double tolerance, int max_iterations,
                           Eigen::VectorXd& x) {
  CgResult out;
  x.setZero(b.size());
  Eigen::VectorXd r = b, Ap(b.size());
  out.residual = r.size() ? r.lpNorm<Eigen::Infinity>() : 0.0;
  if (out.residual <= tolerance) {
    out.converged = true;
    return out;
  }
  Eigen::VectorXd z = precondition(r);
  ++out.iterations;
  Eigen::VectorXd p = z;
  double rz = r.dot(z);
  while (true) {
    multiply(p, Ap);
    const double pAp = p.dot(Ap);
    if (!(pAp > 0) || !std::isfinite(rz)) return out;
    const double alpha = rz / pAp;
    x += alpha * p;
    r -= alpha * Ap;
    out.residual = r.lpNorm<Eigen::Infinity>();
    if (out.residual <= tolerance) {
      out.converged = true;
      return out;
    }
    if (out.iterations >= max_iterations) return out;
    z = precondition(r);
    ++out.iterations;
    const double rz_next = r.dot(z);
    p = z + (rz_next / rz) * p;
    rz = rz_next;
  }
}

}  // namespace ricci
