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

// The curvature residual K - Kbar at u (in T); +inf if a face is no triangle (the first such
// face in `bad_face`). `counted`: the vertices whose residual is measured (empty: every
// referenced vertex). `edge` receives lambda_ij = sqrt(2 eta_ij) e^(u_i / 2) e^(u_j / 2), the
// length in E2 and sinh(l_ij / 2) in H2 (lengths_from turns it into lengths).
//
// No transcendental function per face where the edges are short (H2: every lambda of the face
// at most 1/2). With S = sinh and C = cosh = sqrt(1 + S^2) of the half-lengths x/2, y/2, z/2,
// the addition theorems give the sinh of s = (x + y + z) / 2 and of s - x, s - y, s - z:
//     sinh(s) = sinh(y/2 + z/2) C_x + cosh(y/2 + z/2) S_x,
//     sinh(s - x) = sinh(y/2 + z/2) C_x - cosh(y/2 + z/2) S_x,
//     sinh(y/2 + z/2) = S_y C_z + C_y S_z,  cosh(y/2 + z/2) = C_y C_z + S_y S_z
// (and so on cyclically). Their rounding is a few eps times sinh(s), against eps times s for
// sinh of the differences of rounded lengths: at most 1.4 times that for s <= 3 asinh(1/2);
// longer edges take the half-lengths asinh(lambda) and sinh of their differences. The half angle
// at the corner opposite x, between y and z, is atan(t) with
//     t^2 = tan^2(theta / 2) = F(s-y) F(s-z) / (F(s) F(s-x))   (F = sinh in H2, identity in E2).
// One arctangent per vertex, not one per corner: the corners' half angles are summed as the
// argument of the product of the numbers 1 + i t, each scaled into [1, sqrt 2] in modulus,
// multiplied in the vertex's counter-clockwise order. Each factor turns the product by less
// than pi/2, so the quadrants it passes count the whole turns, and
//     sum of half angles = 2 pi (quarter turns div 4) + arg(product) in [0, 2 pi).
// Each product rounds its argument by about eps: as accurate as summing the angles.
// The vertices are evaluated in parallel (TBB), each on its own: the result does not depend on
// the number of threads.
template <class T>
T residual(const SurfaceMesh& mesh, const ConformalStructure& cs, const std::vector<T>& u,
           const VertexData<double>& target, EdgeData<T>& edge, std::vector<T>& r,
           int* bad_face = nullptr, const std::vector<char>& counted = {}) {
  using std::abs, std::asinh, std::atan2, std::exp, std::sinh, std::sqrt;
  const bool flat = cs.geometry == Geometry::euclidean;
  const int nv = mesh.num_vertices();
  tbb::parallel_for(tbb::blocked_range<int>(0, nv, 4096),
                    [&](const tbb::blocked_range<int>& range) {
                      for (int v = range.begin(); v != range.end(); ++v)
                        r[static_cast<std::size_t>(v)] = exp(u[static_cast<std::size_t>(v)] / T(2));
                    });
  tbb::parallel_for(tbb::blocked_range<int>(0, mesh.num_edges(), 4096),
                    [&](const tbb::blocked_range<int>& range) {
                      for (int i = range.begin(); i != range.end(); ++i) {
                        const Edge e(i);
                        const Halfedge h = SurfaceMesh::halfedge(e);
                        edge[e] = sqrt(T(2) * T(cs.eta[e])) *
                                  r[static_cast<std::size_t>(mesh.tail(h).idx)] *
                                  r[static_cast<std::size_t>(mesh.tip(h).idx)];
                      }
                    });
  const T pi = pi_of<T>();
  const T half(0.5), scale_down(0x1p-64), big(0x1p64);
  std::atomic<int> first_bad{std::numeric_limits<int>::max()};
  auto mark_bad = [&](int f) {
    int seen = first_bad.load(std::memory_order_relaxed);
    while (f < seen && !first_bad.compare_exchange_weak(seen, f, std::memory_order_relaxed)) {
    }
  };
  // t = tan(theta / 2) at the tail of interior halfedge h; false for a face that is no triangle.
  auto half_angle_tangent = [&](Halfedge h, T& t) {
    const T x = edge[SurfaceMesh::edge(mesh.next(h))];  // opposite the corner
    const T y = edge[SurfaceMesh::edge(h)], z = edge[SurfaceMesh::edge(mesh.prev(h))];
    T fs, fx, fy, fz;
    if (flat) {
      const T s = (x + y + z) / T(2);
      fs = s, fx = s - x, fy = s - y, fz = s - z;
    } else if (x <= half && y <= half && z <= half) {
      const T cx = sqrt(T(1) + x * x), cy = sqrt(T(1) + y * y), cz = sqrt(T(1) + z * z);
      const T s_yz = y * cz + cy * z, c_yz = cy * cz + y * z;
      const T s_xz = x * cz + cx * z, c_xz = cx * cz + x * z;
      const T s_xy = x * cy + cx * y, c_xy = cx * cy + x * y;
      fs = s_yz * cx + c_yz * x;
      fx = s_yz * cx - c_yz * x;
      fy = s_xz * cy - c_xz * y;
      fz = s_xy * cz - c_xy * z;
    } else {
      const T a = asinh(x), b = asinh(y), c = asinh(z);  // half-lengths
      fs = sinh(a + b + c), fx = sinh(b + c - a), fy = sinh(a + c - b), fz = sinh(a + b - c);
    }
    if (!(fx > T(0)) || !(fy > T(0)) || !(fz > T(0))) return false;
    t = sqrt(fy * fz / (fs * fx));
    return true;
  };
  tbb::parallel_for(
      tbb::blocked_range<int>(0, nv, 2048), [&](const tbb::blocked_range<int>& range) {
        for (int i = range.begin(); i != range.end(); ++i) {
          const Vertex v(i);
          T re(1), im(0);
          int quarter_turns = 0, quadrant = 0;
          bool ok = true;
          mesh.for_each_outgoing(v, [&](Halfedge h) {
            if (mesh.is_boundary(h)) return;
            T t;
            if (!half_angle_tangent(h, t)) {  // every corner is tried: each bad face gets marked
              mark_bad(mesh.face(h).idx);
              ok = false;
              return;
            }
            if (!ok) return;
            // (re + i im) (1 + i t), scaled by 1 / max(1, t).
            T fr, fi;
            if (t <= T(1)) {
              fr = T(1), fi = t;
            } else {
              fr = T(1) / t, fi = T(1);
            }
            const T nr = re * fr - im * fi, ni = re * fi + im * fr;
            re = nr, im = ni;
            if (abs(re) > big || abs(im) > big) re *= scale_down, im *= scale_down;  // exact
            const int q = re > T(0) && im >= T(0)   ? 0
                          : re <= T(0) && im > T(0) ? 1
                          : re < T(0) && im <= T(0) ? 2
                                                    : 3;
            quarter_turns += (q - quadrant + 4) % 4;
            quadrant = q;
          });
          if (!ok) continue;
          T arg = atan2(im, re);
          if (arg < T(0)) arg += T(2) * pi;
          const T half_sum = T(2) * pi * T(quarter_turns / 4) + arg;
          r[static_cast<std::size_t>(i)] =
              (mesh.is_boundary(v) ? pi : T(2) * pi) - T(target[v]) - T(2) * half_sum;
        }
      });
  if (first_bad.load() != std::numeric_limits<int>::max()) {
    if (bad_face) *bad_face = first_bad.load();
    return T(std::numeric_limits<double>::infinity());
  }
  T worst = T(0);
  for (Vertex v : mesh.vertices())
    if (!mesh.is_isolated(v) && (counted.empty() || counted[static_cast<std::size_t>(v.idx)])) {
      const T x = abs(r[static_cast<std::size_t>(v.idx)]);
      if (worst < x) worst = x;
    }
  return worst;
}

// The lengths from residual's lambda: 2 asinh(lambda) in H2 (in parallel), lambda itself in E2.
template <class T>
void lengths_from(const ConformalStructure& cs, EdgeData<T>& edge) {
  if (cs.geometry == Geometry::euclidean) return;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, edge.size(), 4096),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      using std::asinh;
                      for (std::size_t e = range.begin(); e != range.end(); ++e)
                        edge.raw()[e] = T(2) * asinh(edge.raw()[e]);
                    });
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
  std::vector<T> r(nv);
  int bad_face = -1;
  p.initial_error = p.max_error = residual(mesh, cs, p.u, target, lengths, r, &bad_face, counted);
  if (!std::isfinite(static_cast<double>(p.max_error)))
    throw InvalidInput(
        fmt::format("{}: u is no valid metric in {}: face {} breaks the triangle inequality", who,
                    precision_name, bad_face));
  bool current = true;  // lengths and r are those of p.u
  auto release = [&] {
    std::vector<T>().swap(lengths.raw());
    std::vector<T>().swap(r);
    current = false;
  };
  auto evaluate = [&](const std::vector<T>& at) {
    lengths.raw().assign(static_cast<std::size_t>(mesh.num_edges()), T(0));
    r.assign(nv, T(0));
    return residual(mesh, cs, at, target, lengths, r, nullptr, counted);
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
    lengths_from(cs, lengths);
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
  lengths_from(cs, lengths);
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
