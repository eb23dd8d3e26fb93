#include "ricci/flow/polish_metric.hpp"

#include <fmt/format.h>

#include <Eigen/Sparse>
#include <cmath>
#include <limits>
#include <numbers>

#include "ricci/error.hpp"
#include "ricci/flow/metric_state.hpp"
#include "ricci/linalg/sparse_cholesky.hpp"

namespace ricci {

namespace {

using L = long double;

// Lengths and curvature residual K - Kbar at u (long double); +inf if a face is no triangle.
L residual(const SurfaceMesh& mesh, const ConformalStructure& cs, const std::vector<L>& u,
           const VertexData<double>& target, EdgeData<L>& lengths, std::vector<L>& r,
           int* bad_face = nullptr) {
  for (Edge e : mesh.edges()) {
    const Halfedge h = SurfaceMesh::halfedge(e);
    lengths[e] = 2 * std::asinh(std::sqrt(2 * static_cast<L>(cs.eta[e]) *
                                          std::exp(u[static_cast<std::size_t>(mesh.tail(h).idx)] +
                                                   u[static_cast<std::size_t>(mesh.tip(h).idx)])));
  }
  constexpr L pi = std::numbers::pi_v<L>;
  for (Vertex v : mesh.vertices())
    r[static_cast<std::size_t>(v.idx)] = (mesh.is_boundary(v) ? pi : 2 * pi) - static_cast<L>(target[v]);
  for (Face f : mesh.faces()) {
    const Halfedge h0 = mesh.halfedge(f), h1 = mesh.next(h0), h2 = mesh.next(h1);
    const L a = lengths[SurfaceMesh::edge(h0)], b = lengths[SurfaceMesh::edge(h1)],
            c = lengths[SurfaceMesh::edge(h2)], s = (a + b + c) / 2;
    if (!(s - a > 0) || !(s - b > 0) || !(s - c > 0)) {
      if (bad_face) *bad_face = f.idx;
      return std::numeric_limits<L>::infinity();
    }
    // The angle opposite x, between y and z.
    auto angle = [&](L x, L y, L z) {
      return 2 * std::atan(std::sqrt(std::sinh(s - y) * std::sinh(s - z) / (std::sinh(s) * std::sinh(s - x))));
    };
    // tail(h0) is opposite h1, tail(h1) opposite h2, tail(h2) opposite h0.
    r[static_cast<std::size_t>(mesh.tail(h0).idx)] -= angle(b, a, c);
    r[static_cast<std::size_t>(mesh.tail(h1).idx)] -= angle(c, a, b);
    r[static_cast<std::size_t>(mesh.tail(h2).idx)] -= angle(a, b, c);
  }
  L worst = 0;
  for (Vertex v : mesh.vertices())
    if (!mesh.is_isolated(v)) worst = std::max(worst, std::abs(r[static_cast<std::size_t>(v.idx)]));
  return worst;
}

}  // namespace

PolishedMetric polish_hyperbolic_metric(const SurfaceMesh& mesh, const ConformalStructure& cs,
                                        const VertexData<double>& u,
                                        const VertexData<double>& target, int max_steps) {
  const auto nv = static_cast<std::size_t>(mesh.num_vertices());
  if (cs.geometry != Geometry::hyperbolic || cs.scheme != Scheme::yamabe)
    throw InvalidInput("polish_hyperbolic_metric: needs a hyperbolic vertex-scaling structure");
  if (u.size() != nv || target.size() != nv || cs.eta.size() != static_cast<std::size_t>(mesh.num_edges()))
    throw InvalidInput(fmt::format(
        "polish_hyperbolic_metric: {} factors, {} targets and {} eta for {} vertices and {} edges",
        u.size(), target.size(), cs.eta.size(), nv, mesh.num_edges()));
  PolishedMetric p;
  p.u.assign(u.raw().begin(), u.raw().end());
  p.lengths = EdgeData<L>(static_cast<std::size_t>(mesh.num_edges()), 0.0L);
  std::vector<L> r(nv);
  int bad_face = -1;
  p.initial_error = p.max_error = residual(mesh, cs, p.u, target, p.lengths, r, &bad_face);
  if (!std::isfinite(static_cast<double>(p.max_error)))
    throw InvalidInput(fmt::format(
        "polish_hyperbolic_metric: u is no valid metric in long double: face {} breaks the "
        "triangle inequality",
        bad_face));
  const MetricState state = evaluate_metric(mesh, cs, u);
  if (!state.valid()) throw InvalidInput("polish_hyperbolic_metric: u is no valid metric");
  // Rows of the referenced vertices.
  std::vector<int> row(nv, -1);
  int n = 0;
  for (Vertex v : mesh.vertices())
    if (!mesh.is_isolated(v)) row[static_cast<std::size_t>(v.idx)] = n++;
  const Eigen::SparseMatrix<double> full = curvature_hessian(mesh, state, Geometry::hyperbolic);
  std::vector<Eigen::Triplet<double>> triplets;
  for (int c = 0; c < full.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(full, c); it; ++it) {
      const int i = row[static_cast<std::size_t>(it.row())], j = row[static_cast<std::size_t>(c)];
      if (i >= 0 && j >= 0) triplets.emplace_back(i, j, it.value());
    }
  Eigen::SparseMatrix<double> H(n, n);
  H.setFromTriplets(triplets.begin(), triplets.end());
  SparseCholesky cholesky;
  if (!cholesky.factorize(H)) return p;
  EdgeData<L> trial_lengths = p.lengths;
  std::vector<L> trial_u = p.u, trial_r(nv);
  for (int step = 0; step < max_steps && p.max_error > 0; ++step) {
    Eigen::VectorXd rhs(n);
    for (std::size_t v = 0; v < nv; ++v)
      if (row[v] >= 0) rhs[row[v]] = static_cast<double>(-r[v]);
    const Eigen::VectorXd du = cholesky.solve(rhs);
    for (std::size_t v = 0; v < nv; ++v)
      if (row[v] >= 0) trial_u[v] = p.u[v] + static_cast<L>(du[row[v]]);
    const L worst = residual(mesh, cs, trial_u, target, trial_lengths, trial_r);
    if (!(worst < p.max_error)) break;
    p.max_error = worst;
    p.u = trial_u;
    p.lengths = trial_lengths;
    r = trial_r;
    ++p.steps;
  }
  return p;
}

}  // namespace ricci
