// Discrete surface Ricci flow by Newton's method: the metric of a discrete conformal structure
// whose vertex curvatures reach prescribed targets (Gu, Luo, Yau, Zeng; Zhang et al. 2014;
// DESIGN.md section 3).
//
// Each step solves H du = Kbar - K on the free vertices (H = dK/du, metric_state.hpp;
// assembled in place, hessian_assembly.hpp) - exactly by a Cholesky factorization, or inexactly
// by conjugate gradients preconditioned with the last factorization (FlowOptions::max_krylov) - and
// takes the longest step t in (1, 1/2, 1/4, ...) at which the metric stays valid (after Delaunay
// flips, where the scheme has them) and the residual's 2-norm decreases. In E2 with no fixed u,
// the global scale is the null space of H: one vertex's u is held (the gauge), and at the end u
// is shifted so the total area equals the input's. E2 and H2 Hessians are positive definite on
// the free vertices (sparse Cholesky, symbolic analysis reused until flips change the pattern);
// the S2 Hessian is indefinite (the scale) and near-singular along the Mobius directions, so S2
// steps solve by MINRES preconditioned with the Cholesky factorization of H + 4 D (D: vertex
// areas), or, where that is not positive definite, (H + mu I) du = Kbar - K by LDL^T with a tiny
// mu (Levenberg), which leaves those directions alone. Where a Euclidean vertex-scaling flow
// stalls within 1e-6 of its targets in double, it is finished in long double (precision).
//
// S2's energy is not convex, so the start matters: by default a closed surface first flows in E2
// to the uniform target (2 pi chi / |V|) with Ptolemy flips, and that metric, scaled to the target
// area, starts the spherical flow on the flipped triangulation (see FlowOptions::spherical_start).
//
// Stops when max_i |Kbar_i - K_i| < tolerance (default 1e-10), or with a status saying why not.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ricci/flow/conformal_structure.hpp"
#include "ricci/flow/targets.hpp"

namespace ricci {

class HessianAssembler;
class SparseCholesky;

enum class FlowStatus {
  converged,
  max_iterations,      // tolerance not reached within max_iterations steps
  line_search_failed,  // no step length kept the metric valid and reduced the residual
  solver_failed,       // the Hessian could not be factorized (not positive definite)
};
const char* to_string(FlowStatus s);

struct FlowProgress {
  int iteration = 0;
  double max_error = 0;  // max |Kbar - K| before the step
  double step = 0;       // accepted step length
  int flips = 0;         // flips so far
  std::string phase;     // FlowOptions::phase: which flow of a longer computation this is
};

struct FlowOptions {
  double tolerance = 1e-10;    // on max_i |Kbar_i - K_i|
  int max_iterations = 100;    // Newton steps
  bool delaunay_flips = true;  // intrinsic flips where the scheme supports them
  int max_line_search = 40;    // halvings of the step
  StructureOptions structure;  // radii and mixed eps
  // S2 on a closed surface with no fixed u: start from the E2 uniformization (vertex scaling with
  // flips) scaled to the target area, on its Delaunay triangulation, instead of the input metric.
  bool spherical_start = true;
  std::function<void(const FlowProgress&)> progress;  // called once per step; may be empty
  std::string phase;  // passed to progress, e.g. "exact, no flips" or "Delaunay flips"
  // Give up (status line_search_failed) after this many consecutive steps accepted only at a
  // length below stall_step_length: a flow blocked by the triangle inequality crawls like that,
  // and a caller with a fallback (Delaunay flips) is better served at once. 0: never.
  int stall_steps = 0;
  double stall_step_length = 1.0 / 64;
  // Warm start: conformal factors relative to the input metric's (so 0 everywhere is the input
  // metric), e.g. the u of an earlier flow on the same mesh with nearby targets. Empty: zero.
  // Entries of fixed vertices are ignored (their u comes from the targets), and so is the whole
  // vector when the spherical start applies.
  std::vector<double> initial_u;
  // Inexact Newton (E2, H2): after the first step, each step's system is solved by conjugate
  // gradients preconditioned with the last Cholesky factorization, up to this many iterations;
  // a fresh factorization is made when they would need more (and for the step after one that
  // needed more than half). 0: a factorization every step (exact Newton).
  int max_krylov = 24;
  // The factorization rounded to single precision where conjugate gradients first use it as
  // their preconditioner, after its own (direct) step (SparseCholesky::round_to_single; large
  // factors only): half the memory read per iteration. The iterations' residuals are computed in
  // double as before.
  // Once conjugate gradients preconditioned by a rounded factor fail, or need more than half of
  // max_krylov, the flow rounds no more factorizations (an ill-conditioned Hessian).
  bool single_precision_preconditioner = true;
  // Keep the last Cholesky factorization (E2, H2) in FlowResult::factorization, for a caller that
  // solves with Hessians near the final metric (the long-double polish of polish_metric.hpp uses
  // it as the conjugate gradients' preconditioner instead of analysing and factorizing anew).
  bool keep_factorization = false;
  // When no edge flips, leave FlowResult::triangulation empty instead of copying the input mesh
  // into it (some 57 bytes per face): the caller's mesh is then the result's triangulation.
  bool share_input_triangulation = false;
};

struct FlowResult {
  FlowStatus status = FlowStatus::max_iterations;
  std::string message;        // for a non-converged status: what stopped it, with element indices
  // Final (possibly flipped) connectivity; empty (no faces) with
  // FlowOptions::share_input_triangulation when it is the input's.
  SurfaceMesh triangulation;
  ConformalStructure structure;  // eta on the final triangulation
  VertexData<double> u;
  VertexData<double> relative_u;   // u minus its initial value: what initial_u takes back
  EdgeData<double> lengths;        // final edge lengths on `triangulation`
  VertexData<double> curvature;    // final K
  double area = 0;                 // total area in the background geometry
  double gauss_bonnet_error = 0;   // sum K + e * area - 2 pi chi of the final metric
  double max_curvature_error = 0;  // max |Kbar - K| over the free vertices
  // "double", or "long double" where a Euclidean vertex-scaling flow stalled within 1e-6 of its
  // targets in double and was polished in long double to the tolerance (precision_note: the
  // residual double had reached, and why it stopped).
  std::string precision = "double";
  std::string precision_note;
  int newton_iterations = 0;
  int factorizations = 0;     // numeric Cholesky (or S2 LDL^T) factorizations
  int krylov_iterations = 0;  // preconditioned conjugate-gradient iterations, all steps
  int flips = 0;
  // The flipped edges in order: SurfaceMesh::flip of them, in this order, takes the input
  // triangulation to `triangulation` (topology/flip_tracking.hpp follows the input edges along).
  std::vector<int> flip_log;
  int changed_edges = 0;  // tangential / Thurston: input lengths the scheme could not keep
  std::vector<double> residual_history;  // max error before each step, then the final one
  double seconds = 0;
  // Where the time went: Hessian assembly, numeric factorization (including any symbolic
  // re-analysis after flips), triangular solves, and the line search (flips, metric evaluation).
  double seconds_assembly = 0, seconds_factorization = 0, seconds_solve = 0,
         seconds_line_search = 0;
  // With FlowOptions::keep_factorization, an E2 or H2 flow's last Cholesky factorization: that
  // of the Hessian at some step's metric, a symmetric positive definite operator on the rows
  // `factorization_rows` (vertex -> row, -1 for fixed vertices and the gauge). Its pattern may be
  // an earlier triangulation's (flips keep the vertices, so the rows stay). Empty otherwise.
  // With FlowOptions::single_precision_preconditioner its values may be rounded to float
  // (SparseCholesky::single()): a preconditioner, accurate to about 1e-7 as a direct solver.
  std::shared_ptr<const SparseCholesky> factorization;
  std::vector<int> factorization_rows;
  // With the factorization kept, for a converged flow where no flip came after the last
  // Hessian's pattern: that
  // Hessian filled again at the final metric, on the same rows (the exact double Hessian of the
  // result, for the long-double polish's conjugate gradients). Null otherwise.
  std::shared_ptr<const HessianAssembler> hessian;
};

// The result's triangulation: r.triangulation, or `input` (the mesh the flow was given) where
// FlowOptions::share_input_triangulation left it empty.
inline const SurfaceMesh& result_triangulation(const FlowResult& r, const SurfaceMesh& input) {
  return r.triangulation.num_faces() > 0 ? r.triangulation : input;
}

// A start for H2 and S2 flows from a Euclidean metric in the same discrete conformal class: the
// Euclidean lengths l scaled by s so that their total area equals the area Gauss-Bonnet gives a
// metric with these targets (sum Kbar - 2 pi chi in H2, 2 pi chi - sum Kbar in S2), then
// l_H = 2 asinh(s l / 2), l_S = 2 asin(min(1, s l / 2)) (vertex scaling acts on l, sinh(l / 2)
// and sin(l / 2) alike, so every length cross ratio is kept). Used by ricci_flow for every H2
// flow without fixed u and for the S2 start. Unchanged in E2, when some u is fixed, or when that
// area is not positive (check_targets then refuses the targets).
EdgeData<double> initial_lengths(const SurfaceMesh& mesh, const EdgeData<double>& euclidean,
                                 Geometry geometry, const CurvatureTargets& targets);

// Flows the metric `lengths` of `mesh` (an oriented manifold with one component; lengths in the
// background geometry) to `targets`. Throws TopologyError for several components, InvalidInput
// for inconsistent targets (check_targets) or an invalid initial metric, naming the faces; a flow
// that does not converge is a status.
FlowResult ricci_flow(const SurfaceMesh& mesh, const EdgeData<double>& lengths, Geometry geometry,
                      Scheme scheme, const CurvatureTargets& targets,
                      const FlowOptions& options = {});

// The same, consuming `lengths`: they are freed once the start metric's structure is made, so
// that they do not stay beside the factorization (8 bytes per edge, 12 per face, at the flow's
// peak). The result is the same to the bit. (The S2 start keeps them through its E2 start, whose
// fallback flows them again.)
FlowResult ricci_flow(const SurfaceMesh& mesh, EdgeData<double>&& lengths, Geometry geometry,
                      Scheme scheme, const CurvatureTargets& targets,
                      const FlowOptions& options = {});

}  // namespace ricci
