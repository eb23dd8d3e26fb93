#include "ricci/flow/ricci_energy.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "ricci/error.hpp"

namespace ricci {
namespace {

constexpr double pi = std::numbers::pi;

// Clausen's Cl_2(t) for t in [0, pi]:
//   Cl_2(t) = t - t log t + sum_{k>=1} |B_2k| t^(2k+1) / (2k (2k+1)!),
// whose terms shrink like (t / 2 pi)^(2k); 30 terms reach double precision at t = pi.
double clausen2(double t) {
  if (t == 0) return 0;
  // c_k = |B_2k| / (2k (2k+1)!); 22 terms leave an error below 1e-16 at t = pi.
  static constexpr double c[] = {
      1.38888888888888881e-02, 6.94444444444444444e-05, 7.87351977828168297e-07,
      1.14822163433274551e-08, 1.89788699889709990e-10, 3.38730137095352120e-12,
      6.37263644318318076e-14, 1.24620599129506715e-15, 2.51054446089995455e-17,
      5.17825880609062320e-19, 1.08873573683008492e-20, 2.32574411430208708e-22,
      5.03519521314738965e-24, 1.10264992943812150e-25, 2.43865855090073440e-27,
      5.44014267885625274e-29, 1.22283401312173518e-30, 2.76726346896795083e-32,
      6.30009059183201355e-34, 1.44208683884184764e-35, 3.31709399915954276e-37,
      7.66391355792065838e-39};
  const double t2 = t * t;
  double term = t * t2, sum = t - t * std::log(t);
  for (double ck : c) {
    sum += ck * term;
    term *= t2;
  }
  return sum;
}

}  // namespace

double lobachevsky(double x) {
  // L(x) = Cl_2(2x) / 2, pi-periodic and odd in x; reduce 2x into [0, pi] using oddness and
  // Cl_2(2 pi - t) = -Cl_2(t).
  double t = std::fmod(2 * x, 2 * pi);
  if (t < 0) t += 2 * pi;
  const double sign = t > pi ? -1.0 : 1.0;
  if (t > pi) t = 2 * pi - t;
  return sign * clausen2(t) / 2;
}

double euclidean_yamabe_energy(const SurfaceMesh& mesh, const ConformalStructure& cs,
                               const VertexData<double>& u, const VertexData<double>& target) {
  if (cs.geometry != Geometry::euclidean ||
      std::any_of(cs.eps.raw().begin(), cs.eps.raw().end(), [](int e) { return e != 0; }))
    throw InvalidInput("euclidean_yamabe_energy: needs vertex scaling (eps = 0) in E2");
  auto log_length2 = [&](Edge e) {  // lambda = 2 log l = log(2 eta) + u_i + u_j
    const Halfedge h = SurfaceMesh::halfedge(e);
    return std::log(2 * cs.eta[e]) + u[mesh.tail(h)] + u[mesh.tip(h)];
  };
  double energy = 0;
  for (Face f : mesh.faces()) {
    const Halfedge h0 = mesh.halfedge(f), h1 = mesh.next(h0), h2 = mesh.next(h1);
    // Corner k at the tail of h_k is opposite the edge of h_(k+1).
    const Edge opposite[3] = {SurfaceMesh::edge(h1), SurfaceMesh::edge(h2), SurfaceMesh::edge(h0)};
    Lengths3 l;
    std::array<double, 3> lambda;
    for (int k = 0; k < 3; ++k) {
      lambda[k] = log_length2(opposite[k]);
      l[k] = std::exp(lambda[k] / 2);
    }
    const Angles3 a = triangle_angles(Geometry::euclidean, l);
    for (int k = 0; k < 3; ++k) energy += a[k] * lambda[k] + 2 * lobachevsky(a[k]);
  }
  for (Edge e : mesh.edges()) energy -= pi * log_length2(e);
  for (Vertex v : mesh.vertices())
    if (!mesh.is_isolated(v)) energy += (2 * pi - target[v]) * u[v];
  return energy;
}

}  // namespace ricci
