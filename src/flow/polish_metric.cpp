#include "ricci/flow/polish_metric.hpp"

#include <fmt/format.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Sparse>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <type_traits>
#include <utility>

#include "polish_quad.hpp"
#include "ricci/error.hpp"
#include "ricci/flow/hessian_assembly.hpp"
#include "ricci/flow/metric_state.hpp"
#include "ricci/linalg/conjugate_gradients.hpp"
#include "ricci/linalg/sparse_cholesky.hpp"

namespace ricci {

namespace {

using L = long double;

template <class T>
T pi_of() {
  if constexpr (std::is_same_v<T, quad::Q>)
    return quad::Q(4) * quad::atan(quad::Q(1));
  else if constexpr (std::is_same_v<T, mp::Real>)
    return mp::pi();
  else
    return std::numbers::pi_v<T>;
}

// Lengths and curvature residual K - Kbar at u (in T); +inf if a face is no triangle (the first
// such face in `bad_face`). `counted`: the vertices whose residual is measured (empty: every
// referenced vertex). Lengths and angles are computed in parallel (TBB), the angles of a block of
// faces into `scratch`, and then subtracted from the vertices in face order: the result does not
// depend on the number of threads.
template <class T>
T residual(const SurfaceMesh& mesh, const ConformalStructure& cs, const std::vector<T>& u,
           const VertexData<double>& target, EdgeData<T>& lengths, std::vector<T>& r,
           std::vector<T>& scratch, int* bad_face = nullptr,
           const std::vector<char>& counted = {}) {
  using std::abs, std::asinh, std::atan, std::exp, std::sinh, std::sqrt;
  const bool flat = cs.geometry == Geometry::euclidean;
  tbb::parallel_for(tbb::blocked_range<int>(0, mesh.num_edges(), 4096),
                    [&](const tbb::blocked_range<int>& range) {
                      for (int i = range.begin(); i != range.end(); ++i) {
                        const Edge e(i);
                        const Halfedge h = SurfaceMesh::halfedge(e);
                        const T lambda = sqrt(T(2) * T(cs.eta[e]) *
                                              exp(u[static_cast<std::size_t>(mesh.tail(h).idx)] +
                                                  u[static_cast<std::size_t>(mesh.tip(h).idx)]));
                        lengths[e] = flat ? lambda : T(2) * asinh(lambda);
                      }
                    });
  const T pi = pi_of<T>();
  for (Vertex v : mesh.vertices())
    r[static_cast<std::size_t>(v.idx)] = (mesh.is_boundary(v) ? pi : T(2) * pi) - T(target[v]);
  // Faces in blocks: the angles of a block in parallel, then subtracted in face order (the
  // scratch holds one block, not 3 angles for every face: 48 bytes per face in long double).
  constexpr int block = 1 << 16;
  const int nf = mesh.num_faces();
  scratch.resize(3 * static_cast<std::size_t>(std::min(nf, block)));
  std::atomic<int> first_bad{std::numeric_limits<int>::max()};
  for (int f0 = 0; f0 < nf; f0 += block) {
    const int f1 = std::min(nf, f0 + block);
    tbb::parallel_for(
        tbb::blocked_range<int>(f0, f1, 2048), [&](const tbb::blocked_range<int>& range) {
          for (int i = range.begin(); i != range.end(); ++i) {
            const Face f(i);
            const Halfedge h0 = mesh.halfedge(f), h1 = mesh.next(h0), h2 = mesh.next(h1);
            const T a = lengths[SurfaceMesh::edge(h0)], b = lengths[SurfaceMesh::edge(h1)],
                    c = lengths[SurfaceMesh::edge(h2)], s = (a + b + c) / T(2);
            if (!(s - a > T(0)) || !(s - b > T(0)) || !(s - c > T(0))) {
              int seen = first_bad.load(std::memory_order_relaxed);
              while (i < seen &&
                     !first_bad.compare_exchange_weak(seen, i, std::memory_order_relaxed)) {
              }
              continue;
            }
            // The half-angle law in F = identity (E2) or sinh (H2), each F once: the angle
            // opposite x, between y and z, is 2 atan sqrt(F(s-y) F(s-z) / (F(s) F(s-x))).
            const T fs = flat ? s : sinh(s), fa = flat ? s - a : sinh(s - a),
                    fb = flat ? s - b : sinh(s - b), fc = flat ? s - c : sinh(s - c);
            // tail(h0) is opposite h1 (b), tail(h1) opposite h2 (c), tail(h2) opposite h0 (a).
            T* out = &scratch[3 * static_cast<std::size_t>(i - f0)];
            out[0] = T(2) * atan(sqrt(fa * fc / (fs * fb)));
            out[1] = T(2) * atan(sqrt(fa * fb / (fs * fc)));
            out[2] = T(2) * atan(sqrt(fb * fc / (fs * fa)));
          }
        });
    if (first_bad.load() != std::numeric_limits<int>::max()) {  // the first bad face is here
      if (bad_face) *bad_face = first_bad.load();
      return T(std::numeric_limits<double>::infinity());
    }
    for (int i = f0; i < f1; ++i) {
      const Face f(i);
      const Halfedge h0 = mesh.halfedge(f), h1 = mesh.next(h0), h2 = mesh.next(h1);
      const T* in = &scratch[3 * static_cast<std::size_t>(i - f0)];
      r[static_cast<std::size_t>(mesh.tail(h0).idx)] -= in[0];
      r[static_cast<std::size_t>(mesh.tail(h1).idx)] -= in[1];
      r[static_cast<std::size_t>(mesh.tail(h2).idx)] -= in[2];
    }
  }
  T worst = T(0);
  for (Vertex v : mesh.vertices())
    if (!mesh.is_isolated(v) && (counted.empty() || counted[static_cast<std::size_t>(v.idx)])) {
      const T x = abs(r[static_cast<std::size_t>(v.idx)]);
      if (worst < x) worst = x;
    }
  return worst;
}

// `free`: the vertices whose u moves (and whose residual counts); empty: every referenced one.
// `counted`: the vertices whose residual is measured (empty: as free).
template <class T, class Result>
Result polish(const SurfaceMesh& mesh, const ConformalStructure& cs, const VertexData<double>& u,
              const VertexData<double>& target, int max_steps,
              const std::vector<T>* start = nullptr, const std::vector<char>& free = {},
              const std::vector<char>& counted_in = {},
              PolishPreconditioner preconditioner = {}) {
  const std::vector<char>& counted = counted_in.empty() ? free : counted_in;
  const auto nv = static_cast<std::size_t>(mesh.num_vertices());
  const Geometry geometry = free.empty() ? Geometry::hyperbolic : Geometry::euclidean;
  if (cs.geometry != geometry || cs.scheme != Scheme::yamabe)
    throw InvalidInput(geometry == Geometry::hyperbolic
                           ? "polish_hyperbolic_metric: needs a hyperbolic vertex-scaling structure"
                           : "polish_euclidean_metric: needs a Euclidean vertex-scaling structure");
  if (u.size() != nv || target.size() != nv || cs.eta.size() != static_cast<std::size_t>(mesh.num_edges()))
    throw InvalidInput(fmt::format(
        "polish_hyperbolic_metric: {} factors, {} targets and {} eta for {} vertices and {} edges",
        u.size(), target.size(), cs.eta.size(), nv, mesh.num_edges()));
  Result p;
  if (start && start->size() == nv)
    p.u = *start;
  else
    p.u.assign(u.raw().begin(), u.raw().end());
  const char* precision_name = std::is_same_v<T, quad::Q>    ? "binary128"
                               : std::is_same_v<T, mp::Real> ? mp::kPrecisionName
                                                             : "long double";
  const char* who =
      geometry == Geometry::hyperbolic ? "polish_hyperbolic_metric" : "polish_euclidean_metric";
  // Rows of the referenced vertices.
  std::vector<int> row(nv, -1);
  int n = 0;
  for (Vertex v : mesh.vertices())
    if (!mesh.is_isolated(v) && (free.empty() || free[static_cast<std::size_t>(v.idx)]))
      row[static_cast<std::size_t>(v.idx)] = n++;
  // In long double one step reaches the rounding of the angle sums (about 1e-18 against 3e-15
  // before; a second one only trades rounding): steps stop below 8 eps 2 pi.
  const T floor = std::is_same_v<T, long double>
                      ? T(8 * std::numeric_limits<long double>::epsilon()) * T(2) * pi_of<T>()
                      : T(0);
  // H du = rhs: by conjugate gradients preconditioned with the flow's factorization where one is
  // given for these rows, else (or when they stall) by a factorization of H.
  SparseCholesky cholesky;
  // The preconditioner's rows may number the same vertices in another order (the flow numbers
  // them in its factorization's order): the Hessian is then assembled in that order.
  auto same_vertices = [&](const std::vector<int>& other) {
    if (other.size() != nv) return false;
    std::vector<char> seen(static_cast<std::size_t>(n), 0);
    for (std::size_t v = 0; v < nv; ++v) {
      if ((other[v] >= 0) != (row[v] >= 0)) return false;
      if (other[v] < 0) continue;
      if (other[v] >= n || seen[static_cast<std::size_t>(other[v])]) return false;
      seen[static_cast<std::size_t>(other[v])] = 1;
    }
    return true;
  };
  bool krylov = preconditioner.factor && preconditioner.rows &&
                preconditioner.factor->factorized() && same_vertices(*preconditioner.rows);
  if (krylov) row = *preconditioner.rows;
  // A given Hessian is used where its rows are the preconditioner's; else it is let go of here,
  // not kept beside the one assembled below.
  if (!krylov || (preconditioner.hessian && preconditioner.hessian->lower().rows() != n))
    preconditioner.hessian.reset();
  const std::shared_ptr<const HessianAssembler>& given = preconditioner.hessian;
  // The Hessian first, from the double state, which is freed right after (some 60 bytes per face
  // at the polish's peak, where the flow's factor may still be alive). The Hessian itself is
  // freed after each solve, before the trial's extended lengths are made, and assembled again,
  // the same, where a further step solves by conjugate gradients (rare: one step mostly reaches
  // the floor below).
  std::optional<HessianAssembler> hessian;
  auto assemble = [&] {
    hessian.emplace(mesh, row, n);
    const MetricState state = evaluate_metric(mesh, cs, u);
    if (!state.valid())
      throw InvalidInput(
          state.invalid_faces.empty()
              ? fmt::format("{}: u is no valid metric", who)
              : fmt::format("{}: u is no valid metric in double: face {} breaks the triangle "
                            "inequality",
                            who, state.invalid_faces.front()));
    hessian->fill(mesh, state, geometry);
  };
  if (!given) assemble();
  // One array each of lengths and residuals: a trial overwrites them, and a rejected trial (rare)
  // evaluates the accepted u again. They are freed across the solves of the steps, where the
  // Hessian and the Krylov vectors are alive beside the caller's factor (about 70 bytes per face
  // in long double); a factorization of the polish's own, where no preconditioner is given, is
  // made before the first step, with them alive.
  EdgeData<T> lengths(static_cast<std::size_t>(mesh.num_edges()), T(0));
  std::vector<T> r(nv), scratch;
  int bad_face = -1;
  p.initial_error = p.max_error =
      residual(mesh, cs, p.u, target, lengths, r, scratch, &bad_face, counted);
  if (!std::isfinite(static_cast<double>(p.max_error)))
    throw InvalidInput(
        fmt::format("{}: u is no valid metric in {}: face {} breaks the triangle inequality", who,
                    precision_name, bad_face));
  bool current = true;  // lengths and r are those of p.u
  auto release = [&] {
    std::vector<T>().swap(lengths.raw());
    std::vector<T>().swap(r);
    std::vector<T>().swap(scratch);
    current = false;
  };
  auto evaluate = [&](const std::vector<T>& at) {
    lengths.raw().assign(static_cast<std::size_t>(mesh.num_edges()), T(0));
    r.assign(nv, T(0));
    return residual(mesh, cs, at, target, lengths, r, scratch, nullptr, counted);
  };
  auto solve = [&](const Eigen::VectorXd& rhs, Eigen::VectorXd& du) {
    const HessianAssembler& H = given ? *given : *hessian;
    if (krylov) {
      const CgResult cg = preconditioned_cg(
          [&](const Eigen::VectorXd& x, Eigen::VectorXd& y) { H.multiply(x, y); },
          [&](const Eigen::VectorXd& b) { return preconditioner.factor->solve(b); }, rhs,
          std::max(1e-7 * rhs.lpNorm<Eigen::Infinity>(), 0.25 * static_cast<double>(floor)), 40,
          du);
      p.krylov_iterations += cg.iterations;
      if (cg.converged && du.allFinite()) return true;
      krylov = false;
    }
    if (!cholesky.factorized() && !cholesky.factorize(H.lower())) return false;
    du = cholesky.solve(rhs);
    return true;
  };
  if (!krylov && !cholesky.factorize(hessian->lower())) {
    p.lengths = std::move(lengths);
    return p;
  }
  for (int step = 0; step < max_steps && p.max_error > floor; ++step) {
    Eigen::VectorXd du;
    {
      Eigen::VectorXd rhs(n);
      for (std::size_t v = 0; v < nv; ++v)
        if (row[v] >= 0) rhs[row[v]] = static_cast<double>(-r[v]);
      release();
      if (!hessian && !given && (krylov || !cholesky.factorized())) assemble();
      if (!solve(rhs, du)) break;
    }
    hessian.reset();
    preconditioner.hessian.reset();  // a further step assembles the Hessian at the double state
    std::vector<T> trial_u = p.u;
    for (std::size_t v = 0; v < nv; ++v)
      if (row[v] >= 0) trial_u[v] += T(du[row[v]]);
    du.resize(0);
    const T worst = evaluate(trial_u);
    if (!(worst < p.max_error)) break;  // lengths and r are the trial's: made again below
    p.max_error = worst;
    p.u = std::move(trial_u);
    current = true;
    ++p.steps;
  }
  if (!current) evaluate(p.u);
  p.lengths = std::move(lengths);
  return p;
}

}  // namespace

PolishedMetric polish_hyperbolic_metric(const SurfaceMesh& mesh, const ConformalStructure& cs,
                                        const VertexData<double>& u,
                                        const VertexData<double>& target, int max_steps,
                                        PolishPreconditioner preconditioner) {
  return polish<L, PolishedMetric>(mesh, cs, u, target, max_steps, nullptr, {}, {},
                                   std::move(preconditioner));
}

PolishedMetric polish_euclidean_metric(const SurfaceMesh& mesh, const ConformalStructure& cs,
                                       const VertexData<double>& u, const CurvatureTargets& targets,
                                       int held_vertex, int max_steps,
                                       PolishPreconditioner preconditioner) {
  const auto nv = static_cast<std::size_t>(mesh.num_vertices());
  if (targets.curvature.size() != nv || targets.fixed.size() != nv)
    throw InvalidInput(
        fmt::format("polish_euclidean_metric: targets for {} and {} vertices, not {}",
                    targets.curvature.size(), targets.fixed.size(), nv));
  std::vector<char> free(nv, 0), counted(nv, 0);
  bool any = false;
  for (Vertex v : mesh.vertices())
    if (!mesh.is_isolated(v) && !targets.fixed[v] && v.idx != held_vertex) {
      free[static_cast<std::size_t>(v.idx)] = 1;
      any = true;
    }
  // The held vertex's residual is what the others leave (Gauss-Bonnet): it is measured too.
  for (Vertex v : mesh.vertices())
    counted[static_cast<std::size_t>(v.idx)] =
        free[static_cast<std::size_t>(v.idx)] || (v.idx == held_vertex && !mesh.is_isolated(v));
  if (!any) {
    PolishedMetric p;
    p.u.assign(u.raw().begin(), u.raw().end());
    return p;
  }
  return polish<L, PolishedMetric>(mesh, cs, u, targets.curvature, max_steps, nullptr, free,
                                   counted, std::move(preconditioner));
}

PolishedMetricQuad polish_hyperbolic_metric_quad(const SurfaceMesh& mesh,
                                                 const ConformalStructure& cs,
                                                 const VertexData<double>& u,
                                                 const VertexData<double>& target,
                                                 int max_steps) {
  return polish<quad::Q, PolishedMetricQuad>(mesh, cs, u, target, max_steps);
}

PolishedMetricMP polish_hyperbolic_metric_mp(const SurfaceMesh& mesh, const ConformalStructure& cs,
                                             const VertexData<double>& u,
                                             const VertexData<double>& target, int max_steps,
                                             const std::vector<mp::Real>* start) {
  return polish<mp::Real, PolishedMetricMP>(mesh, cs, u, target, max_steps, start);
}

}  // namespace ricci
