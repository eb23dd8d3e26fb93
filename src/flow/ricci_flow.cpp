#include "ricci/flow/ricci_flow.hpp"

#include <fmt/format.h>

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "ricci/error.hpp"
#include "ricci/flow/delaunay_flips.hpp"
#include "ricci/flow/hessian_assembly.hpp"
#include "ricci/flow/metric_state.hpp"
#include "ricci/flow/polish_metric.hpp"
#include "ricci/geometry/triangle.hpp"
#include "ricci/linalg/conjugate_gradients.hpp"
#include "ricci/linalg/minres.hpp"
#include "ricci/linalg/sparse_cholesky.hpp"

namespace ricci {
namespace {

// Residual Kbar - K on the free vertices, in the order of `free`.
Eigen::VectorXd residual(const MetricState& s, const CurvatureTargets& t,
                         const std::vector<int>& free) {
  Eigen::VectorXd r(static_cast<Eigen::Index>(free.size()));
  for (std::size_t k = 0; k < free.size(); ++k)
    r[static_cast<Eigen::Index>(k)] = t.curvature.raw()[free[k]] - s.curvature.raw()[free[k]];
  return r;
}

// A third of the area of each face at each of its corners, per row (row_of[v] >= 0).
std::vector<double> vertex_areas(const SurfaceMesh& mesh, const MetricState& state,
                                 Geometry geometry, const std::vector<int>& row_of, int rows) {
  std::vector<double> area(static_cast<std::size_t>(rows), 0.0);
  for (Face f : mesh.faces()) {
    const Halfedge h[3] = {mesh.halfedge(f), mesh.next(mesh.halfedge(f)),
                           mesh.next(mesh.next(mesh.halfedge(f)))};
    const double a = triangle_area(
        geometry, {state.length[SurfaceMesh::edge(h[1])], state.length[SurfaceMesh::edge(h[2])],
                   state.length[SurfaceMesh::edge(h[0])]});
    for (const Halfedge x : h) {
      const int row = row_of[static_cast<std::size_t>(mesh.tail(x).idx)];
      if (row >= 0) area[static_cast<std::size_t>(row)] += a / 3;
    }
  }
  return area;
}

std::string describe_invalid(const MetricState& s) {
  if (!s.invalid_edges.empty())
    return fmt::format("{} edges have no real length: edges {}", s.invalid_edges.size(),
                       format_indices(s.invalid_edges));
  return fmt::format("{} faces violate the triangle inequality: faces {}", s.invalid_faces.size(),
                     format_indices(s.invalid_faces));
}

}  // namespace

EdgeData<double> initial_lengths(const SurfaceMesh& mesh, const EdgeData<double>& euclidean,
                                 Geometry geometry, const CurvatureTargets& targets) {
  if (geometry == Geometry::euclidean) return euclidean;
  double target_sum = 0;
  for (Vertex v : mesh.vertices()) {
    if (targets.fixed[v] && !mesh.is_isolated(v)) return euclidean;
    target_sum += targets.curvature[v];
  }
  const double gb = 2 * std::numbers::pi * mesh.euler_characteristic();
  const double target_area = geometry == Geometry::hyperbolic ? target_sum - gb : gb - target_sum;
  double area = 0;
  for (Face f : mesh.faces()) {
    const Halfedge h0 = mesh.halfedge(f), h1 = mesh.next(h0), h2 = mesh.next(h1);
    area += triangle_area(Geometry::euclidean,
                          {euclidean[SurfaceMesh::edge(h0)], euclidean[SurfaceMesh::edge(h1)],
                           euclidean[SurfaceMesh::edge(h2)]});
  }
  if (!(target_area > 0) || !(area > 0)) return euclidean;
  // Scaled by s to the target area, then converted so that the discrete conformal class is the
  // Euclidean one: vertex scaling acts on l (E2), sinh(l / 2) (H2) and sin(l / 2) (S2) alike, so
  // the start keeps every length cross ratio when sinh(l_H / 2) = s l / 2, sin(l_S / 2) = s l / 2.
  const double s = std::sqrt(target_area / area);
  EdgeData<double> out = euclidean;
  for (double& l : out.raw())
    l = geometry == Geometry::hyperbolic ? 2 * std::asinh(s * l / 2)
                                         : 2 * std::asin(std::min(1.0, s * l / 2));
  return out;
}

const char* to_string(FlowStatus s) {
  switch (s) {
    case FlowStatus::converged:
      return "converged";
    case FlowStatus::max_iterations:
      return "max_iterations";
    case FlowStatus::line_search_failed:
      return "line_search_failed";
    case FlowStatus::solver_failed:
      return "solver_failed";
  }
  return "?";
}

namespace {

// Frees the arrays of `state`; evaluate_metric makes them again.
void release(MetricState& state) {
  std::vector<double>().swap(state.length.raw());
  std::vector<std::array<double, 2>>().swap(state.length_derivative.raw());
  std::vector<double>().swap(state.angle.raw());
  std::vector<double>().swap(state.curvature.raw());
}

// `init`: the structure of the start metric (make_conformal_structure), made by the caller so
// that the start lengths need not live through the flow.
FlowResult newton_flow(const SurfaceMesh& mesh, StructureInit init, Geometry geometry,
                       Scheme scheme, const CurvatureTargets& targets, const FlowOptions& options,
                       std::chrono::steady_clock::time_point start) {
  FlowResult r;
  r.structure = std::move(init.structure);
  r.u = init.u;
  r.changed_edges = init.changed_edges;
  if (!options.initial_u.empty() && options.initial_u.size() != r.u.size())
    throw InvalidInput(fmt::format("ricci_flow: initial_u has {} values for {} vertices",
                                   options.initial_u.size(), r.u.size()));
  bool any_fixed = false;
  for (Vertex v : mesh.vertices()) {
    if (targets.fixed[v] && !mesh.is_isolated(v)) {
      r.u[v] += targets.fixed_u[v];
      any_fixed = true;
    } else if (!options.initial_u.empty()) {
      r.u[v] += options.initial_u[v.idx];
    }
  }
  const bool flips = options.delaunay_flips && supports_delaunay_flips(r.structure);
  const bool power_flips = options.delaunay_flips && supports_power_delaunay_flips(r.structure);
  const int max_flips = 100 * mesh.num_edges() + 1000;
  // The triangulation is the input's until an edge flips: r.triangulation is a copy of its own
  // from then on (`own`), and otherwise gets the input at the end, once the factorization's
  // memory is released (at 1M faces the copy is 55 MB that need not be there at the peak).
  bool own = power_flips;  // power flips are tried without a test first
  if (own) r.triangulation = mesh;
  auto tri = [&]() -> const SurfaceMesh& { return own ? r.triangulation : mesh; };
  if (flips && !is_delaunay(mesh, r.structure, r.u)) {
    if (!own) r.triangulation = mesh;
    own = true;
    r.flips += make_delaunay(r.triangulation, r.structure, r.u, max_flips, &r.flip_log).flips;
  }
  // One state for the whole flow: each line-search trial is evaluated into it (restored below
  // when no trial is accepted). E2 and H2 steps free its arrays across their solve, where the
  // flow peaks, and the first trial allocates them again (pages the allocator has just given
  // back, faulted in again at once: a few milliseconds at 1M faces).
  MetricState state;
  evaluate_metric(tri(), r.structure, r.u, state);
  if (!state.valid())
    throw InvalidInput("ricci_flow: the initial metric is not valid: " + describe_invalid(state));
  int version = 0;  // of the triangulation: counts the accepted steps that flipped edges
  // Power-Delaunay flips are isometric: curvature and area stay, only the triangulation moves.
  auto power_flip = [&] {
    if (!power_flips) return;
    const int n =
        make_power_delaunay(r.triangulation, r.structure, r.u, max_flips, &r.flip_log).flips;
    if (n == 0) return;
    r.flips += n;
    ++version;
    evaluate_metric(tri(), r.structure, r.u, state);
  };
  power_flip();
  const double initial_area = state.area;

  // Free vertices carry a target; in E2 without fixed vertices the first one is the gauge.
  std::vector<int> free, row_of(static_cast<std::size_t>(mesh.num_vertices()), -1);
  for (Vertex v : mesh.vertices())
    if (!mesh.is_isolated(v) && !targets.fixed[v]) free.push_back(v.idx);
  const bool gauge = geometry == Geometry::euclidean && !any_fixed && !free.empty();
  int unknowns = 0;
  for (std::size_t k = gauge ? 1 : 0; k < free.size(); ++k) row_of[free[k]] = unknowns++;

  SparseCholesky cholesky;
  bool round = options.single_precision_preconditioner;  // round factorizations to single
  // The Hessian's pattern follows the triangulation: rebuilt when flips change it (version).
  // (Held by a shared pointer: FlowResult::hessian takes it over without a copy.)
  std::shared_ptr<HessianAssembler> hessian;
  int hessian_version = -1;
  bool refactorize = true;  // the next step factorizes its own Hessian
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt;  // S2
  int ldlt_version = -1;
  bool s2_factor = false, s2_minres = false;  // a usable S2 factorization; which kind
  int s2_version = -1;
  bool chord = false;  // the last S2 step solved with an earlier step's factorization
  int polish_steps = 0;
  Eigen::VectorXd res = residual(state, targets, free);
  int stalled = 0;  // consecutive steps accepted only at lengths below stall_step_length
  for (int iter = 0;; ++iter) {
    const double err = free.empty() ? 0.0 : res.lpNorm<Eigen::Infinity>();
    r.residual_history.push_back(err);
    // A chord step (S2) converges only linearly: one that lands just below the tolerance is
    // followed by up to three more, to 1e-2 of it, as far as the residual still falls, so that
    // the metric is as accurate as an exact Newton step would leave it.
    if (err < options.tolerance &&
        (!chord || err < 1e-2 * options.tolerance || polish_steps >= 3)) {
      r.status = FlowStatus::converged;
      break;
    }
    if (err < options.tolerance) ++polish_steps;
    if (iter >= options.max_iterations && err < options.tolerance) {  // while polishing
      r.status = FlowStatus::converged;
      break;
    }
    if (iter >= options.max_iterations) {
      r.status = FlowStatus::max_iterations;
      r.message = fmt::format("max |Kbar - K| = {:.3g} after {} Newton steps (tolerance {:.3g})",
                              err, iter, options.tolerance);
      break;
    }
    auto clock = std::chrono::steady_clock::now();
    auto lap = [&clock] {
      const auto now = std::chrono::steady_clock::now();
      const double dt = std::chrono::duration<double>(now - clock).count();
      clock = now;
      return dt;
    };
    if (!hessian || hessian_version != version) {
      hessian.reset();  // the old pattern freed before the new one is built
      hessian = std::make_shared<HessianAssembler>(tri(), row_of, unknowns);
      // On the first pattern, the rows are renumbered in the factorization's own order
      // (SparseCholesky::analyze_permuted): CHOLMOD then factorizes the assembled Hessian in place,
      // without a permuted copy. Later patterns (after flips) keep this numbering.
      if (hessian_version < 0 && unknowns > 0 &&
          !(geometry == Geometry::spherical && options.max_krylov <= 0)) {  // S2: LDL^T only
        const std::vector<int> p = cholesky.analyze_permuted(hessian->lower());
        std::vector<int> pinv(p.size());
        for (std::size_t k = 0; k < p.size(); ++k)
          pinv[static_cast<std::size_t>(p[k])] = static_cast<int>(k);
        for (int& row : row_of)
          if (row >= 0) row = pinv[static_cast<std::size_t>(row)];
        hessian.reset();
        hessian = std::make_shared<HessianAssembler>(tri(), row_of, unknowns);
      }
      hessian_version = version;
    }
    hessian->fill(tri(), state, geometry);
    r.seconds_assembly += lap();
    // With the gauge, the residual's mean is the rounding error of Gauss-Bonnet (sum K = 2 pi chi
    // holds exactly in exact arithmetic, so no u changes it); removing it spreads that error
    // evenly instead of leaving all of it on the held vertex, where it grows with |V|.
    const double mean = gauge ? res.mean() : 0.0;
    Eigen::VectorXd rhs(unknowns);
    for (std::size_t k = 0; k < free.size(); ++k)
      if (row_of[free[k]] >= 0) rhs[row_of[free[k]]] = res[static_cast<Eigen::Index>(k)] - mean;
    Eigen::VectorXd step;
    if (geometry == Geometry::spherical) {
      // MINRES on this step's Hessian, preconditioned by the Cholesky factorization of an
      // earlier one plus 4 D (D: vertex areas; positive definite near the uniformization, where
      // the Hessian has one negative direction, the scale, and three near-null Mobius ones),
      // to the same forcing tolerance as the conjugate gradients below. Where that shifted
      // matrix is not positive definite: chord steps on an LDL^T factorization of H + mu I,
      // kept while each step still divides the residual by 10 or more (checked after the line
      // search).
      const Eigen::SparseMatrix<double>& H = hessian->lower();
      // Factorizes for this step: Cholesky of H + 4 D for MINRES when allowed and positive
      // definite, else LDL^T of H + mu I. False when neither works.
      auto factor_s2 = [&](bool allow_minres) {
        Eigen::SparseMatrix<double> shifted = H;
        s2_minres = false;
        if (allow_minres) {
          const std::vector<double> area = vertex_areas(tri(), state, geometry, row_of, unknowns);
          for (int k = 0; k < unknowns; ++k)
            shifted.valuePtr()[shifted.outerIndexPtr()[k]] += 4 * area[static_cast<std::size_t>(k)];
          s2_minres = cholesky.factorize(shifted);
          ++r.factorizations;
        }
        if (!s2_minres) {
          double diag = 0;
          for (int k = 0; k < unknowns; ++k)
            diag = std::max(diag, std::abs(H.valuePtr()[H.outerIndexPtr()[k]]));
          shifted = H;
          for (int k = 0; k < unknowns; ++k)
            shifted.valuePtr()[shifted.outerIndexPtr()[k]] += 1e-10 * diag;
          if (ldlt_version != version) ldlt.analyzePattern(shifted);
          ldlt.factorize(shifted);
          ldlt_version = version;
          ++r.factorizations;
        }
        s2_version = version;
        s2_factor = s2_minres || ldlt.info() == Eigen::Success;
        return s2_factor;
      };
      const bool refactorize_now =
          refactorize || options.max_krylov <= 0 || !s2_factor || s2_version != version;
      if (refactorize_now) {
        const bool ok = factor_s2(options.max_krylov > 0);
        r.seconds_factorization += lap();
        if (!ok) {
          r.status = FlowStatus::solver_failed;
          r.message = "the spherical Hessian could not be factorized";
          break;
        }
      }
      bool solved = false;
      if (s2_minres) {
        const double tol = std::max(std::min(0.1, err) * err, 1e-3 * options.tolerance);
        auto minres = [&] {
          const CgResult mr = preconditioned_minres(
              [&](const Eigen::VectorXd& x, Eigen::VectorXd& y) { hessian->multiply(x, y); },
              [&](const Eigen::VectorXd& b) { return cholesky.solve(b); }, rhs, tol,
              2 * options.max_krylov, step);
          r.krylov_iterations += mr.iterations;
          refactorize = mr.iterations > options.max_krylov;
          return mr.converged && step.allFinite();
        };
        solved = minres();
        if (!solved && !refactorize_now) {  // a stale preconditioner: a fresh one, once
          r.seconds_solve += lap();
          factor_s2(true);
          r.seconds_factorization += lap();
          solved = s2_minres && minres();
        }
        chord = false;
      }
      if (!solved) {
        if (s2_minres) {  // MINRES did not get there: this step by LDL^T
          r.seconds_solve += lap();
          const bool ok = factor_s2(false);
          r.seconds_factorization += lap();
          if (!ok) {
            r.status = FlowStatus::solver_failed;
            r.message = "the spherical Hessian could not be factorized";
            break;
          }
          chord = false;
        } else {
          chord = !refactorize_now;
        }
        step = ldlt.solve(rhs);
      }
      r.seconds_solve += lap();
    } else {
      // Nothing reads the state again before the line search evaluates the trial into it, and
      // the solves are where the flow peaks (the factorization, the Krylov vectors): its arrays
      // are freed meanwhile (about 40 bytes per face; on the 1.57M-face genus-2 surface, peak
      // RSS 901 -> 874 MB). Kept through the steps by conjugate gradients alone, they saved 0.03
      // s of faults at 1M faces but raised the peak of the 6.8M-face sphere and the 4M-face disk
      // by 8 bytes per face (the Krylov vectors and the state outgrow the factorization's
      // workspace there).
      release(state);
      // Inexact Newton: conjugate gradients on this step's Hessian, preconditioned by the last
      // factorization, to the forcing tolerance min(0.1, err) err (superlinear convergence), but
      // at least 1e-3 of the flow's tolerance, so that the last step lands well below it as an
      // exact step would; a fresh factorization when they would not get there in max_krylov
      // iterations.
      bool direct = refactorize || options.max_krylov <= 0 || !cholesky.factorized();
      // The factorization now only preconditions: rounded to single precision (once, here,
      // where conjugate gradients first use it), each of their solves reads half the memory.
      // Small factors are not rounded (their solves are sequential). Should the rounding leave
      // no usable factor (values out of float's range), this step factorizes afresh.
      if (!direct && round) {
        cholesky.round_to_single();
        direct = !cholesky.factorized();
      }
      if (!direct) {
        const double tol = std::max(std::min(0.1, err) * err, 1e-3 * options.tolerance);
        const CgResult cg = preconditioned_cg(
            [&](const Eigen::VectorXd& x, Eigen::VectorXd& y) { hessian->multiply(x, y); },
            [&](const Eigen::VectorXd& b) { return cholesky.solve(b); }, rhs, tol,
            options.max_krylov, step);
        r.krylov_iterations += cg.iterations;
        r.seconds_solve += lap();
        direct = !cg.converged;
        // Slow convergence: the factorization is stale; the next step makes a fresh one.
        refactorize = cg.iterations > options.max_krylov / 2;
        // With a rounded factor, that may be the rounding: the next ones stay double.
        if (refactorize && cholesky.single()) round = false;
      }
      if (direct) {
        const bool factorized = cholesky.factorize(hessian->lower());
        ++r.factorizations;
        r.seconds_factorization += lap();
        if (!factorized) {
          evaluate_metric(tri(), r.structure, r.u, state);  // read after the loop
          r.status = FlowStatus::solver_failed;
          r.message = "the Hessian is not positive definite (numerically)";
          break;
        }
        step = cholesky.solve(rhs);
        refactorize = false;
        r.seconds_solve += lap();
      }
    }

    // Backtracking on the residual norm, keeping the metric valid.
    const double norm0 = res.norm();
    double t = 1;
    bool accepted = false;
    std::string last_failure;
    for (int ls = 0; ls <= options.max_line_search; ++ls, t /= 2) {
      VertexData<double> u_trial = r.u;
      for (int v = 0; v < mesh.num_vertices(); ++v)
        if (row_of[v] >= 0) u_trial.raw()[v] += t * step[row_of[v]];
      SurfaceMesh tri_trial;
      ConformalStructure cs_trial;
      int trial_flips = 0;
      std::vector<int> trial_log;
      // A flipped copy only where the trial metric is not Delaunay on the current triangulation.
      const bool flipping = flips && !is_delaunay(tri(), r.structure, u_trial);
      if (flipping) {
        tri_trial = tri();
        cs_trial = r.structure;
        trial_flips = make_delaunay(tri_trial, cs_trial, u_trial, max_flips, &trial_log).flips;
      }
      const SurfaceMesh& trial_tri = flipping ? tri_trial : tri();
      const ConformalStructure& cs = flipping ? cs_trial : r.structure;
      evaluate_metric(trial_tri, cs, u_trial, state);  // the trial, in place
      if (!state.valid()) {
        last_failure = describe_invalid(state);
        continue;
      }
      Eigen::VectorXd res_trial = residual(state, targets, free);
      if (!(res_trial.norm() < (1 - 1e-4 * t) * norm0)) {
        last_failure = fmt::format("the residual did not decrease (|r| {:.3g} -> {:.3g})", norm0,
                                   res_trial.norm());
        continue;
      }
      r.u = std::move(u_trial);
      if (flipping) {
        r.triangulation = std::move(tri_trial);
        own = true;
        r.structure = std::move(cs_trial);
        r.flips += trial_flips;
        r.flip_log.insert(r.flip_log.end(), trial_log.begin(), trial_log.end());
        if (trial_flips > 0) ++version;
      }
      res = std::move(res_trial);
      accepted = true;
      power_flip();
      break;
    }
    // No trial accepted: `state` holds the last one; back to the metric at r.u.
    if (!accepted) evaluate_metric(tri(), r.structure, r.u, state);
    r.seconds_line_search += lap();
    ++r.newton_iterations;
    if (options.progress) options.progress({iter + 1, err, accepted ? t : 0.0, r.flips, options.phase});
    if (geometry == Geometry::spherical && accepted && !s2_minres)
      refactorize = !(res.lpNorm<Eigen::Infinity>() < 0.1 * err);
    stalled = accepted && t < options.stall_step_length ? stalled + 1 : 0;
    if (accepted && options.stall_steps > 0 && stalled >= options.stall_steps &&
        !(res.lpNorm<Eigen::Infinity>() < options.tolerance)) {
      r.status = FlowStatus::line_search_failed;
      r.message = fmt::format(
          "Newton step {}: {} consecutive steps were accepted only at lengths below {:.3g} (last "
          "{:.3g}): the metric is blocked on this triangulation",
          iter + 1, stalled, options.stall_step_length, t);
      break;
    }
    if (!accepted && err < options.tolerance) {  // a polishing chord step that found nothing
      r.status = FlowStatus::converged;
      break;
    }
    if (!accepted) {
      r.status = FlowStatus::line_search_failed;
      r.message = fmt::format(
          "Newton step {}: no step length down to 2^-{} was acceptable; at the smallest: {}{}",
          iter + 1, options.max_line_search, last_failure,
          flips || power_flips     ? ""
          : options.delaunay_flips ? " (this scheme has no Delaunay flips in this geometry)"
                                   : " (Delaunay flips were switched off)");
      break;
    }
  }

  // Where double precision runs out - a Euclidean vertex-scaling flow whose line search found no
  // decrease within 1e-6 of its targets, above the tolerance (needles, whose angles double
  // rounds to about 1e-9) - the metric is polished in long double (polish_metric.hpp); when that
  // reaches the tolerance at every free vertex, the held one included, and the rounded metric
  // is valid, the flow converges and says so in `precision`. A flow that ran out of steps is not
  // a precision stall and keeps its status.
  double extended_error = -1;
  const double double_error = free.empty() ? 0.0 : res.lpNorm<Eigen::Infinity>();
  if (r.status == FlowStatus::line_search_failed && geometry == Geometry::euclidean &&
      scheme == Scheme::yamabe && supports_delaunay_flips(r.structure) && state.valid() &&
      double_error < 1e-6) {
    PolishedMetric p;
    p.max_error = std::numeric_limits<long double>::infinity();
    try {
      PolishPreconditioner pre;
      if (cholesky.factorized()) pre = {&cholesky, &row_of, nullptr};
      p = polish_euclidean_metric(tri(), r.structure, r.u, targets, gauge ? free[0] : -1, 12, pre);
    } catch (const std::exception&) {
      // no valid metric in long double, or no memory for it: the double result stands
    }
    VertexData<double> rounded = r.u;
    for (std::size_t v = 0; v < p.u.size(); ++v) rounded.raw()[v] = static_cast<double>(p.u[v]);
    MetricState polished;
    if (p.max_error < options.tolerance) polished = evaluate_metric(tri(), r.structure, rounded);
    if (p.max_error < options.tolerance && polished.valid()) {
      r.u = std::move(rounded);
      state = std::move(polished);
      r.residual_history.push_back(static_cast<double>(p.max_error));
      r.precision = "long double";
      r.precision_note = fmt::format(
          "in double the residual stalled at {:.3g} ({}: {}); {} long-double Newton steps took it "
          "to {:.3g}",
          double_error, to_string(r.status), r.message, p.steps, static_cast<double>(p.max_error));
      r.status = FlowStatus::converged;
      r.message.clear();
      extended_error = static_cast<double>(p.max_error);
    }
  }
  if (gauge && state.area > 0 && state.valid()) {
    // Scale only: every E2 length formula is homogeneous of degree 1 in e^u. A face at the edge
    // of the triangle inequality may still break it when the scaled lengths round (maxplanck's
    // inversive-distance flow without flips stops with one such face): the metric then stays
    // unscaled, and valid.
    VertexData<double> unscaled = r.u;
    const double shift = 0.5 * std::log(initial_area / state.area);
    for (double& x : r.u.raw()) x += shift;
    evaluate_metric(tri(), r.structure, r.u, state);
    if (!state.valid()) {
      r.u = std::move(unscaled);
      evaluate_metric(tri(), r.structure, r.u, state);
    }
  }
  r.relative_u = r.u;
  for (Vertex v : mesh.vertices()) r.relative_u[v] -= init.u[v];
  r.curvature = state.curvature;
  r.area = state.area;
  r.gauss_bonnet_error = gauss_bonnet_error(tri(), r.curvature, r.area, geometry);
  r.lengths = state.length;
  r.max_curvature_error = 0;
  for (int v : free)
    r.max_curvature_error = std::max(
        r.max_curvature_error, std::abs(targets.curvature.raw()[v] - state.curvature.raw()[v]));
  // Measured in long double where the metric was polished there (double rounds it to ~1e-9).
  if (extended_error >= 0) r.max_curvature_error = extended_error;
  const bool keep = options.keep_factorization && geometry != Geometry::spherical &&
                    cholesky.factorized();
  if (keep && r.status == FlowStatus::converged && hessian && hessian_version == version &&
      state.valid()) {
    hessian->fill(tri(), state, geometry);  // at the final metric
    r.hessian = std::move(hessian);
  }
  hessian.reset();
  if (keep) {
    r.factorization = std::make_shared<const SparseCholesky>(std::move(cholesky));
    r.factorization_rows = row_of;
  }
  cholesky = SparseCholesky();
  // Nothing flipped: the input's, copied once the factor is freed (or shared with the caller).
  if (!own && !options.share_input_triangulation) r.triangulation = mesh;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

bool is_closed(const SurfaceMesh& mesh) {
  for (Vertex v : mesh.vertices())
    if (mesh.is_boundary(v)) return false;
  return true;
}

// The flow of `lengths`; `owned`, when given, is `lengths` itself, the caller's to consume: it is
// freed as soon as the start's structure is made (8 bytes per edge less at the flow's peak).
FlowResult flow_lengths(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                        EdgeData<double>* owned, Geometry geometry, Scheme scheme,
                        const CurvatureTargets& targets, const FlowOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  // Targets, gauge and Gauss-Bonnet are per surface: several components would each need their
  // own (and the held vertex would leave the others' scale free).
  int components = 0;
  mesh.vertex_components(&components);
  if (components != 1)
    throw TopologyError(
        fmt::format("ricci_flow: the mesh has {} connected components; flow one surface at a time",
                    components));
  check_targets(mesh, targets, geometry);
  const bool any_fixed = std::any_of(targets.fixed.raw().begin(), targets.fixed.raw().end(),
                                     [](char f) { return f != 0; });
  auto structure = [&](const SurfaceMesh& m, const EdgeData<double>& l, Geometry g, Scheme sc) {
    return make_conformal_structure(m, l, g, sc, options.structure);
  };
  auto release = [owned] {
    if (owned) std::vector<double>().swap(owned->raw());
  };
  if (geometry == Geometry::hyperbolic && !any_fixed) {
    // The Euclidean input lengths, scaled to the target area, are the hyperbolic start: the
    // discrete conformal class then does not depend on the input's scale.
    StructureInit init =
        structure(mesh, initial_lengths(mesh, lengths, geometry, targets), geometry, scheme);
    release();
    return newton_flow(mesh, std::move(init), geometry, scheme, targets, options, start);
  }
  if (geometry != Geometry::spherical || !options.spherical_start || any_fixed ||
      !is_closed(mesh)) {
    StructureInit init = structure(mesh, lengths, geometry, scheme);
    release();
    return newton_flow(mesh, std::move(init), geometry, scheme, targets, options, start);
  }

  // S2 start: the E2 uniformization (vertex scaling with flips, Kbar = 2 pi chi / |V|) scaled to
  // the target area is a spherical metric whose curvatures are already close to uniform, on a
  // Delaunay triangulation; the spherical Newton steps then only polish it. (The input lengths
  // stay: the S2 flow falls back to them when the E2 start does not converge.)
  FlowOptions pre_options = options;
  pre_options.progress = {};
  pre_options.share_input_triangulation = false;  // the S2 flow starts on pre's triangulation
  pre_options.keep_factorization = false;
  pre_options.initial_u.clear();
  FlowResult pre =
      newton_flow(mesh, structure(mesh, lengths, Geometry::euclidean, Scheme::yamabe),
                  Geometry::euclidean, Scheme::yamabe, uniform_targets(mesh), pre_options, start);
  if (pre.status != FlowStatus::converged) {
    // The fallback: the S2 flow from the input lengths, timed on its own as before.
    const auto fallback_start = std::chrono::steady_clock::now();
    StructureInit init = structure(mesh, lengths, geometry, scheme);
    release();
    return newton_flow(mesh, std::move(init), geometry, scheme, targets, options, fallback_start);
  }
  release();
  const auto s2_start = std::chrono::steady_clock::now();
  StructureInit s2_init = structure(
      pre.triangulation, initial_lengths(pre.triangulation, pre.lengths, geometry, targets),
      geometry, scheme);
  FlowOptions s2_options = options;
  s2_options.initial_u.clear();  // relative to a different start metric
  FlowResult r = newton_flow(pre.triangulation, std::move(s2_init), geometry, scheme, targets,
                             s2_options, s2_start);
  // The S2 flow's input is pre's triangulation: shared only when that is the caller's mesh.
  if (r.triangulation.num_faces() == 0 && !(options.share_input_triangulation && pre.flips == 0))
    r.triangulation = std::move(pre.triangulation);
  r.flips += pre.flips;
  r.flip_log.insert(r.flip_log.begin(), pre.flip_log.begin(), pre.flip_log.end());
  r.newton_iterations += pre.newton_iterations;
  r.factorizations += pre.factorizations;
  r.krylov_iterations += pre.krylov_iterations;
  r.seconds += pre.seconds;
  return r;
}

}  // namespace

FlowResult ricci_flow(const SurfaceMesh& mesh, const EdgeData<double>& lengths, Geometry geometry,
                      Scheme scheme, const CurvatureTargets& targets, const FlowOptions& options) {
  return flow_lengths(mesh, lengths, nullptr, geometry, scheme, targets, options);
}

FlowResult ricci_flow(const SurfaceMesh& mesh, EdgeData<double>&& lengths, Geometry geometry,
                      Scheme scheme, const CurvatureTargets& targets, const FlowOptions& options) {
  return flow_lengths(mesh, lengths, &lengths, geometry, scheme, targets, options);
}

}  // namespace ricci
