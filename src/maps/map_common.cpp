#include "map_common.hpp"

#include <fmt/format.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "ricci/error.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/layout/flat_layout.hpp"
#include "ricci/layout/untangle.hpp"
#include "ricci/linalg/sparse_cholesky.hpp"
#include "ricci/geometry/triangle.hpp"

namespace ricci::maps_detail {
namespace {

constexpr double pi = std::numbers::pi;

// R with sum_e 2 asin(l_e / 2R) = 2 pi (the circumradius of the inscribed polygon), by
// bisection; NaN if no such R exists with the centre inside (an edge longer than all others
// together would need it outside).
double circumradius(const std::vector<double>& l) {
  double lmax = 0, sum = 0;
  for (double x : l) {
    lmax = std::max(lmax, x);
    sum += x;
  }
  auto g = [&](double R) {
    double s = 0;
    for (double x : l) s += 2 * std::asin(std::min(1.0, x / (2 * R)));
    return s - 2 * pi;
  };
  double lo = lmax / 2, hi = std::max(sum, lo);
  if (g(lo) < 0) return std::numeric_limits<double>::quiet_NaN();
  for (int it = 0; it < 200 && hi - lo > 1e-16 * hi; ++it) {
    const double mid = (lo + hi) / 2;
    (g(mid) > 0 ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

// Anderson acceleration (type II, window m) of a fixed-point iteration x <- f(x): the next iterate
// combines the last m residuals g = f(x) - x so as to minimise the extrapolated residual in the
// least-squares sense. Affine combinations keep sum x (= 2 pi chi), which Gauss-Bonnet needs.
class Anderson {
 public:
  explicit Anderson(int m) : m_(m) {}
  Eigen::VectorXd next(const Eigen::VectorXd& x, const Eigen::VectorXd& fx) {
    const Eigen::VectorXd g = fx - x;
    if (has_last_) {
      dx_.push_back(x - last_x_);
      dg_.push_back(g - last_g_);
      if (static_cast<int>(dx_.size()) > m_) {
        dx_.erase(dx_.begin());
        dg_.erase(dg_.begin());
      }
    }
    last_x_ = x;
    last_g_ = g;
    has_last_ = true;
    if (dx_.empty()) return fx;
    const Eigen::Index k = static_cast<Eigen::Index>(dx_.size());
    Eigen::MatrixXd DG(x.size(), k), DX(x.size(), k);
    for (Eigen::Index j = 0; j < k; ++j) {
      DG.col(j) = dg_[static_cast<std::size_t>(j)];
      DX.col(j) = dx_[static_cast<std::size_t>(j)];
    }
    const Eigen::VectorXd gamma = DG.colPivHouseholderQr().solve(g);
    return x + g - (DX + DG) * gamma;
  }

 private:
  int m_;
  bool has_last_ = false;
  Eigen::VectorXd last_x_, last_g_;
  std::vector<Eigen::VectorXd> dx_, dg_;
};

}  // namespace

FlowRun flow_with_flip_fallback(const std::function<FlowResult(const FlowOptions&)>& flow,
                                FlowOptions fo, const MapOptions& options, bool use_flips,
                                int stall_steps, double stall_step_length,
                                const std::string& phase) {
  FlowRun run;
  if (!use_flips) {
    // A flow that can reach its target on this triangulation does so in a few steps; one that
    // stalls at the triangle inequality is better restarted with flips than pushed on.
    fo.delaunay_flips = false;
    fo.phase = phase + "exact, no flips";
    if (options.allow_flips) {
      fo.max_iterations = std::min(fo.max_iterations, 30);
      fo.stall_steps = stall_steps;
      fo.stall_step_length = stall_step_length;
    }
    run.result = flow(fo);
    if (run.result.status == FlowStatus::converged || !options.allow_flips) return run;
    run.discarded_iterations = run.result.newton_iterations;
    run.discarded_seconds = run.result.seconds;
    run.discarded_factorizations = run.result.factorizations;
    run.discarded_krylov = run.result.krylov_iterations;
    run.result = FlowResult();  // its factor and arrays are not kept beside the next flow's
    fo.initial_u.clear();       // the failed run's u may be far off
  }
  fo.delaunay_flips = true;
  fo.phase = phase + "Delaunay flips";
  fo.max_iterations = options.max_iterations;
  fo.stall_steps = 0;  // with flips there is no fallback left: let it crawl
  run.used_flips = true;
  run.result = flow(fo);
  return run;
}

namespace {

FlowOptions flat_options(const MapOptions& options, const std::vector<double>& initial_u) {
  FlowOptions fo;
  fo.tolerance = options.tolerance;
  fo.max_iterations = options.max_iterations;
  fo.progress = options.progress;
  fo.initial_u = initial_u;
  return fo;
}

}  // namespace

std::function<EdgeData<double>()> lengths_once(EdgeData<double>& first, const SurfaceMesh& mesh,
                                               std::span<const Vec3> positions) {
  return [&first, &mesh, positions, used = false]() mutable {
    if (used) return edge_lengths(mesh, positions);
    used = true;
    return std::exchange(first, EdgeData<double>());
  };
}

FlowRun flat_flow(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                  const CurvatureTargets& targets, const MapOptions& options, bool use_flips,
                  const std::vector<double>& initial_u, double stall_step_length) {
  return flow_with_flip_fallback(
      [&](const FlowOptions& fo) {
        return ricci_flow(mesh, lengths, Geometry::euclidean, Scheme::yamabe, targets, fo);
      },
      flat_options(options, initial_u), options, use_flips, 2, stall_step_length);
}

FlowRun flat_flow(const SurfaceMesh& mesh, const std::function<EdgeData<double>()>& lengths,
                  const CurvatureTargets& targets, const MapOptions& options, bool use_flips,
                  const std::vector<double>& initial_u, double stall_step_length) {
  return flow_with_flip_fallback(
      [&](const FlowOptions& fo) {
        return ricci_flow(mesh, lengths(), Geometry::euclidean, Scheme::yamabe, targets, fo);
      },
      flat_options(options, initial_u), options, use_flips, 2, stall_step_length);
}

// Vertex images from the layout of the flow's final triangulation, and the input faces drawn
// straight between them.
void finish(ConformalMap& map, const SurfaceMesh& mesh, std::span<const Vec3> positions) {
  // Boundary vertices are pinned; those of holes (loops drawn clockwise: the surface is on their
  // left) may have ear tips reflected into the hole.
  std::vector<char> pinned(static_cast<std::size_t>(mesh.num_vertices()), 0);
  for (const BoundaryLoop& loop : mesh.boundary_loops()) {
    double area2 = 0;
    const std::size_t n = loop.vertices.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 a = map.vertex_uv[loop.vertices[i].idx], b = map.vertex_uv[loop.vertices[(i + 1) % n].idx];
      area2 += a.x() * b.y() - a.y() * b.x();
    }
    for (Vertex v : loop.vertices) pinned[v.idx] = area2 < 0 ? 2 : 1;
  }
  const UntangleResult untangled = untangle(mesh, map.vertex_uv, pinned);
  map.untangled_vertices = untangled.moved_vertices;
  map.ear_tips = untangled.ear_tips;
  // Crowding: a face whose image is below 1e-10 of the domain's size carries fewer than six
  // significant digits in double precision.
  Eigen::AlignedBox2d box;
  for (Vertex v : mesh.vertices())
    if (!mesh.is_isolated(v)) box.extend(map.vertex_uv[v.idx]);
  const double size = box.isEmpty() ? 0.0 : box.diagonal().norm();
  // The corners and the crowded faces per face, in parallel (each face on its own; the crowded
  // ones gathered in face order after).
  map.corner_uv.resize(3 * static_cast<std::size_t>(mesh.num_faces()));
  std::vector<char> crowded(static_cast<std::size_t>(mesh.num_faces()), 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, mesh.num_faces(), 8192),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int f = r.begin(); f != r.end(); ++f) {
                        const auto vs = mesh.face_vertices(Face(f));
                        double longest = 0;
                        for (int k = 0; k < 3; ++k) {
                          const Vec2& a = map.vertex_uv[vs[k].idx];
                          map.corner_uv[3 * static_cast<std::size_t>(f) + k] = a;
                          longest = std::max(longest, (a - map.vertex_uv[vs[(k + 1) % 3].idx]).norm());
                        }
                        crowded[static_cast<std::size_t>(f)] = !(longest >= 1e-10 * size);
                      }
                    });
  map.crowded_faces.clear();
  for (std::size_t f = 0; f < crowded.size(); ++f)
    if (crowded[f]) map.crowded_faces.push_back(static_cast<int>(f));
  map.distortion = input_distortion(mesh, positions, map.corner_uv);
}

Distortion input_distortion(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                            std::span<const Vec2> corner_uv) {
  return measure_distortion(positions.first(static_cast<std::size_t>(mesh.num_vertices())),
                            mesh.triangles(), corner_uv);
}

std::vector<double> harmonic_measure(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                                     int center) {
  const auto nv = static_cast<std::size_t>(mesh.num_vertices());
  std::vector<int> row(nv, -1);
  int n = 0;
  for (Vertex v : mesh.vertices())
    if (!mesh.is_boundary(v) && !mesh.is_isolated(v)) row[v.idx] = n++;
  // w_ij = (cot alpha + cot beta) / 2 per edge, from the angles opposite it.
  std::vector<double> w(static_cast<std::size_t>(mesh.num_edges()), 0.0);
  for (Face f : mesh.faces()) {
    const Halfedge h0 = mesh.halfedge(f);
    const Halfedge hs[3] = {h0, mesh.next(h0), mesh.next(mesh.next(h0))};
    const Lengths3 l = {lengths[SurfaceMesh::edge(hs[1])], lengths[SurfaceMesh::edge(hs[2])],
                        lengths[SurfaceMesh::edge(hs[0])]};  // l[k] opposite corner k
    if (!is_valid_triangle(Geometry::euclidean, l)) return {};
    // The angle at corner k is opposite halfedge hs[(k + 1) % 3].
    for (int k = 0; k < 3; ++k)
      w[SurfaceMesh::edge(hs[(k + 1) % 3]).idx] += 0.5 * euclidean_cotangent(l, k);
  }
  std::vector<Eigen::Triplet<double>> t;
  std::vector<double> diag(static_cast<std::size_t>(n), 0.0);
  for (Edge e : mesh.edges()) {
    const Halfedge h = SurfaceMesh::halfedge(e);
    const int i = row[mesh.tail(h).idx], j = row[mesh.tip(h).idx];
    if (i >= 0) diag[static_cast<std::size_t>(i)] += w[e.idx];
    if (j >= 0) diag[static_cast<std::size_t>(j)] += w[e.idx];
    if (i >= 0 && j >= 0) t.emplace_back(std::max(i, j), std::min(i, j), -w[e.idx]);
  }
  for (int i = 0; i < n; ++i) t.emplace_back(i, i, diag[static_cast<std::size_t>(i)]);
  Eigen::SparseMatrix<double> L(n, n);
  L.setFromTriplets(t.begin(), t.end());
  SparseCholesky chol;
  if (row[center] < 0 || !chol.factorize(L)) return {};
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  b[row[center]] = 1;
  const Eigen::VectorXd g = chol.solve(b);
  std::vector<double> flux(nv, 0.0);
  for (Edge e : mesh.edges()) {
    const Halfedge h = SurfaceMesh::halfedge(e);
    const Vertex a = mesh.tail(h), c = mesh.tip(h);
    if (row[a.idx] >= 0 && row[c.idx] < 0) flux[c.idx] += w[e.idx] * g[row[a.idx]];
    if (row[c.idx] >= 0 && row[a.idx] < 0) flux[a.idx] += w[e.idx] * g[row[c.idx]];
  }
  return flux;
}

void take_flow(ConformalMap& map, const FlowRun& run) {
  map.status = run.result.status;
  map.message = run.result.message;
  map.max_curvature_error = run.result.max_curvature_error;
  map.newton_iterations += run.result.newton_iterations + run.discarded_iterations;
  map.seconds_flow += run.result.seconds + run.discarded_seconds;
  map.factorizations += run.result.factorizations + run.discarded_factorizations;
  map.krylov_iterations += run.result.krylov_iterations + run.discarded_krylov;
  map.flow_assembly_s += run.result.seconds_assembly;
  map.flow_factorization_s += run.result.seconds_factorization;
  map.flow_solve_s += run.result.seconds_solve;
  map.flow_line_search_s += run.result.seconds_line_search;
  map.flow_precision = run.result.precision;
  map.precision_note = run.result.precision_note;
  map.flips = run.result.flips;
  map.used_flips = map.used_flips || run.used_flips;
}

void require_topology(const SurfaceMesh& mesh, int genus, int min_boundaries, int max_boundaries,
                      const char* what, const char* who) {
  int components = 0;
  mesh.vertex_components(&components);
  const auto topo = mesh.component_topology();
  if (components == 1 && topo[0].genus == genus && topo[0].boundaries >= min_boundaries &&
      topo[0].boundaries <= max_boundaries)
    return;
  throw TopologyError(
      fmt::format("{}: needs {}, got {} component(s){}", who, what, components,
                  components == 0 ? std::string()
                                  : fmt::format(", the first of genus {} with {} boundary loops",
                                                topo[0].genus, topo[0].boundaries)));
}

int choose_outer_loop(const std::vector<BoundaryLoop>& loops, const EdgeData<double>& lengths,
                      int outer_vertex, const char* who) {
  int best = -1;
  double longest = -1;
  for (std::size_t k = 0; k < loops.size(); ++k) {
    const auto& vs = loops[k].vertices;
    if (outer_vertex >= 0) {
      if (std::find(vs.begin(), vs.end(), Vertex(outer_vertex)) != vs.end())
        return static_cast<int>(k);
      continue;
    }
    double len = 0;
    for (Halfedge h : loops[k].halfedges) len += lengths[SurfaceMesh::edge(h)];
    if (len > longest) {
      longest = len;
      best = static_cast<int>(k);
    }
  }
  if (best < 0)
    throw InvalidInput(
        fmt::format("{}: vertex {} (outer) is not on the boundary", who, outer_vertex));
  return best;
}

RoundBoundaries round_boundaries(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                                 const std::vector<BoundaryLoop>& loops,
                                 const std::vector<int>& sign, const MapOptions& options,
                                 int max_outer_iterations, const char* who, ConformalMap& map) {
  RoundBoundaries out;
  CurvatureTargets targets = flat_targets(mesh, false);
  // Start: equal turning per loop (2 pi in total on the outer loop, -2 pi on each hole).
  for (std::size_t k = 0; k < loops.size(); ++k)
    for (Vertex v : loops[k].vertices)
      targets.curvature[v] =
          sign[k] * 2 * std::numbers::pi / static_cast<double>(loops[k].vertices.size());
  std::size_t total = 0;
  for (const BoundaryLoop& loop : loops) total += loop.vertices.size();
  FlowRun run;
  bool use_flips = false;
  Anderson accelerator(5);
  out.radius.assign(loops.size(), 0.0);
  std::vector<std::vector<double>> l(loops.size());
  for (map.outer_iterations = 1;; ++map.outer_iterations) {
    run =
        flat_flow(mesh, lengths, targets, options, use_flips,
                  map.outer_iterations == 1 ? std::vector<double>{} : run.result.relative_u.raw());
    use_flips = use_flips || run.used_flips;
    take_flow(map, run);
    if (run.result.status != FlowStatus::converged) return out;
    Eigen::VectorXd x(static_cast<Eigen::Index>(total)), fx(static_cast<Eigen::Index>(total));
    Eigen::Index at = 0;
    for (std::size_t k = 0; k < loops.size(); ++k) {
      const std::size_t n = loops[k].vertices.size();
      l[k].resize(n);
      for (std::size_t i = 0; i < n; ++i)
        l[k][i] = run.result.lengths[SurfaceMesh::edge(loops[k].halfedges[i])];
      out.radius[k] = circumradius(l[k]);
      if (!std::isfinite(out.radius[k])) {
        map.status = FlowStatus::line_search_failed;
        map.message = fmt::format(
            "{}: on boundary loop {} an edge is longer than the rest of the loop together", who, k);
        return out;
      }
      std::vector<double> theta(n);
      for (std::size_t i = 0; i < n; ++i)
        theta[i] = 2 * std::asin(std::min(1.0, l[k][i] / (2 * out.radius[k])));
      for (std::size_t i = 0; i < n; ++i, ++at) {
        x[at] = targets.curvature[loops[k].vertices[i]];
        fx[at] = sign[k] * (theta[(i + n - 1) % n] + theta[i]) / 2;
      }
    }
    const double change = (fx - x).lpNorm<Eigen::Infinity>();
    if (change < options.tolerance) break;
    const Eigen::VectorXd next = accelerator.next(x, fx);
    at = 0;
    for (const BoundaryLoop& loop : loops)
      for (Vertex v : loop.vertices) {
        // A turning angle must stay inside (-pi, pi); fall back to the plain update if not.
        targets.curvature[v] = std::abs(next[at]) < std::numbers::pi ? next[at] : fx[at];
        ++at;
      }
    if (map.outer_iterations >= max_outer_iterations) {
      map.status = FlowStatus::max_iterations;
      map.message = fmt::format(
          "{}: the boundary turning angles still changed by {:.3g} after {} iterations "
          "(tolerance {:.3g})",
          who, change, map.outer_iterations, options.tolerance);
      return out;
    }
  }
  out.layout = layout_flat(run.result.triangulation, run.result.lengths).vertex.raw();
  out.flow = run;
  // Each circle's centre, from every edge of its loop: at distance sqrt(R^2 - (l/2)^2) to the
  // left of the edge for the outer loop, to the right for a hole.
  for (std::size_t k = 0; k < loops.size(); ++k) {
    const std::size_t n = loops[k].vertices.size();
    const double R = out.radius[k];
    Vec2 c = Vec2::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 a = out.layout[loops[k].vertices[i].idx];
      const Vec2 b = out.layout[loops[k].vertices[(i + 1) % n].idx];
      const Vec2 d = (b - a).normalized();
      c += (a + b) / 2 +
           sign[k] * std::sqrt(std::max(0.0, R * R - l[k][i] * l[k][i] / 4)) * Vec2(-d.y(), d.x());
    }
    out.center.push_back(c / static_cast<double>(n));
  }
  return out;
}

}  // namespace ricci::maps_detail
