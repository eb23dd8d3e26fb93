// Hyperbolic uniformization (maps/hyperbolic_map.hpp): area 4 pi (g - 1), the Fuchsian relation,
// hyperbolic generators, invariance of traces and systole, on the shipped double torus and every
// closed genus >= 2 mesh of ../shared/meshes.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <complex>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <utility>

#include "fixtures.hpp"
#include "ricci/error.hpp"
#include "ricci/flow/hessian_assembly.hpp"
#include "ricci/flow/metric_state.hpp"
#include "ricci/flow/polish_metric.hpp"
#include "ricci/flow/ricci_flow.hpp"
#include "ricci/flow/targets.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/maps/hyperbolic_map.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/subdivide.hpp"
#include "test_paths.hpp"
#include "uniformized.hpp"

namespace ricci {
namespace {

constexpr double pi = std::numbers::pi;

void expect_uniformized(const HyperbolicMap& map, int genus, double relation_tolerance) {
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  EXPECT_EQ(map.genus, genus);
  EXPECT_NEAR(map.hyperbolic_area / (4 * pi * (genus - 1)), 1, 1e-8);
  EXPECT_LE(map.relation_error, relation_tolerance);
  ASSERT_EQ(static_cast<int>(map.generators.size()), 2 * genus);
  for (const Mobius& g : map.generators) {
    EXPECT_NEAR(std::abs(g.determinant() - 1.0), 0, 1e-12 * g.cwiseAbs2().maxCoeff());
    EXPECT_GT(std::abs(g.trace().real()), 2);  // hyperbolic
  }
  EXPECT_GT(map.systole, 0);
}

TEST(HyperbolicMap, DoubleTorusUniformizes) {
  const TriangleMesh t = read_mesh(test::data_dir() / "double-torus.obj").mesh;
  const SurfaceMesh m(t);
  const HyperbolicMap map = map_to_hyperbolic(m, t.positions);
  expect_uniformized(map, 2, 1e-8);
  EXPECT_TRUE(map.canonical);
  EXPECT_EQ(map.distortion.flipped_faces, 0);
  // The canonical octagon: one vertex cycle, so its interior angles sum to 2 pi and its area
  // (8 - 2) pi - 2 pi is the surface's 4 pi.
  ASSERT_EQ(map.polygon.size(), 8u);
  EXPECT_NEAR(map.polygon_angle_sum, 2 * pi, 1e-9);
  for (const Vec2& p : map.polygon) EXPECT_LT(p.norm(), 1.0);
  for (const Vec2& p : map.corner_uv) EXPECT_LT(p.norm(), 1.0);  // inside the Poincare disk
}

// The map's parallel parts (the polish beside the root search's sweeps, the development, the
// placement into the polygon, the distortion) give the same bits on one thread as on all.
TEST(HyperbolicMap, TheSameOnOneThreadAsOnAll) {
  const TriangleMesh t = subdivide_midpoint(read_mesh(test::data_dir() / "double-torus.obj").mesh);
  const SurfaceMesh m(t);
  HyperbolicMap one;
  {
    tbb::global_control serial(tbb::global_control::max_allowed_parallelism, 1);
    one = map_to_hyperbolic(m, t.positions);
  }
  const HyperbolicMap all = map_to_hyperbolic(m, t.positions);
  ASSERT_EQ(one.status, FlowStatus::converged);
  const std::array<double, 4> scalars_one = {one.relation_error, one.systole,
                                             one.polished_curvature_error, one.distortion.qc_mean};
  const std::array<double, 4> scalars_all = {all.relation_error, all.systole,
                                             all.polished_curvature_error, all.distortion.qc_mean};
  EXPECT_EQ(scalars_one, scalars_all);
  EXPECT_TRUE(one.generators == all.generators);
  EXPECT_TRUE(one.corner_uv == all.corner_uv);
}

std::complex<double> act_on(const Mobius& m, const Vec2& p) {
  const std::complex<double> z(p.x(), p.y());
  return (m(0, 0) * z + m(0, 1)) / (m(1, 0) * z + m(1, 1));
}

Vec2 klein(const Vec2& p) { return 2 * p / (1 + p.squaredNorm()); }

bool inside(const std::vector<Vec2>& polygon, const Vec2& x) {  // crossing number
  bool in = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Vec2 a = klein(polygon[i]), b = klein(polygon[j]);
    if ((a.y() > x.y()) != (b.y() > x.y()) &&
        x.x() < (b.x() - a.x()) * (x.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

// The fundamental domain is the canonical octagon: every face has its centroid inside, the side
// pairings carry paired sides onto each other, and the two copies of every seam edge are related
// by a side pairing (or two, near the corners).
TEST(HyperbolicMap, DoubleTorusDomainIsTheCanonicalOctagon) {
  const TriangleMesh t = read_mesh(test::data_dir() / "double-torus.obj").mesh;
  const SurfaceMesh m(t);
  const HyperbolicMap map = map_to_hyperbolic(m, t.positions);
  ASSERT_EQ(map.status, FlowStatus::converged);
  ASSERT_EQ(map.domain, "canonical_polygon");
  const std::size_t n = map.polygon.size();
  ASSERT_EQ(n, 8u);
  ASSERT_EQ(map.polygon_pairings.size(), n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto j = static_cast<std::size_t>(map.polygon_partner[k]);
    EXPECT_EQ(map.polygon_partner[j], static_cast<int>(k));
    const Mobius& T = map.polygon_pairings[k];
    auto near = [&](std::complex<double> z, const Vec2& p) {
      return std::abs(z - std::complex<double>(p.x(), p.y()));
    };
    EXPECT_LT(near(act_on(T, map.polygon[j]), map.polygon[(k + 1) % n]), 1e-9);
    EXPECT_LT(near(act_on(T, map.polygon[(j + 1) % n]), map.polygon[k]), 1e-9);
    EXPECT_NEAR(std::abs(T.determinant() - 1.0), 0, 1e-9);
  }
  EXPECT_EQ(map.distortion.flipped_faces, 0);
  for (Face f : m.faces()) {
    Vec2 c = Vec2::Zero();
    for (int k = 0; k < 3; ++k) c += klein(map.corner_uv[3 * static_cast<std::size_t>(f.idx) + static_cast<std::size_t>(k)]) / 3;
    if (!inside(map.polygon, c)) {
      double dmin = 1;
      for (std::size_t k = 0; k < n; ++k) {
        const Vec2 a = klein(map.polygon[k]), b = klein(map.polygon[(k + 1) % n]);
        const Vec2 d = b - a;
        const double tt = std::clamp((c - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
        dmin = std::min(dmin, (a + tt * d - c).norm());
      }
      ADD_FAILURE() << "face " << f.idx << " centroid " << c.transpose() << " dist " << dmin;
    }
  }
  // Seams: an edge whose faces disagree on its ends' positions is a copy of its other side
  // under a pairing or a product of two.
  std::vector<Mobius> moves;
  for (const Mobius& a : map.polygon_pairings) {
    moves.push_back(a);
    for (const Mobius& b : map.polygon_pairings) moves.push_back(a * b);
  }
  int seams = 0;
  for (Edge e : m.edges()) {
    const Halfedge h = SurfaceMesh::halfedge(e);
    const Face f = m.face(h), g = m.face(SurfaceMesh::twin(h));
    auto corner = [&](Face face, Vertex v) {
      const auto vs = m.face_vertices(face);
      const int k = vs[0] == v ? 0 : vs[1] == v ? 1 : 2;
      return map.corner_uv[3 * static_cast<std::size_t>(face.idx) + static_cast<std::size_t>(k)];
    };
    const Vertex a = m.tail(h), b = m.tip(h);
    if ((corner(f, a) - corner(g, a)).norm() < 1e-12 && (corner(f, b) - corner(g, b)).norm() < 1e-12)
      continue;
    ++seams;
    double best = 1;
    for (const Mobius& T : moves) {
      const double d = std::abs(act_on(T, corner(g, a)) - std::complex<double>(corner(f, a).x(), corner(f, a).y())) +
                       std::abs(act_on(T, corner(g, b)) - std::complex<double>(corner(f, b).x(), corner(f, b).y()));
      best = std::min(best, d);
    }
    EXPECT_LT(best, 1e-7) << "edge " << e.idx;  // measured 6.3e-9: the layout's own seams
  }
  EXPECT_GT(seams, 50);
}

// polygon_angle_sum against the regular hyperbolic n-gon of interior angle alpha, whose
// circumradius R has cosh R = cot(pi / n) cot(alpha / 2): n alpha, 2 pi for the genus-2 octagon
// (alpha = pi / 4); and the double torus's canonical polygon, a fundamental polygon, sums to 2 pi.
TEST(FundamentalPolygon, AngleSumMatchesRegularPolygonsAndTheDoubleTorus) {
  const long double lpi = std::numbers::pi_v<long double>;
  for (const auto& [n, alpha] : {std::pair<int, long double>{8, lpi / 4},
                                 {12, lpi / 6},
                                 {5, lpi / 3},
                                 {8, lpi / 2 - 0.1L}}) {
    const long double R = std::acosh(1 / std::tan(lpi / n) / std::tan(alpha / 2));
    FundamentalPolygon P;
    for (int k = 0; k < n; ++k)
      P.corners.push_back(std::polar(std::tanh(R / 2), 2 * lpi * k / n + 0.3L));
    EXPECT_NEAR(static_cast<double>(polygon_angle_sum(P)), static_cast<double>(n * alpha), 1e-12)
        << n << "-gon";
  }
  const TriangleMesh t = read_mesh(test::data_dir() / "double-torus.obj").mesh;
  const HyperbolicMap map = map_to_hyperbolic(SurfaceMesh(t), t.positions);
  ASSERT_EQ(map.status, FlowStatus::converged);
  std::vector<MobiusL> gens;
  for (const Mobius& g : map.generators) gens.push_back(g.cast<std::complex<long double>>());
  EXPECT_NEAR(static_cast<double>(polygon_angle_sum(canonical_polygon(gens))), 2 * std::numbers::pi,
              1e-9);
  EXPECT_NEAR(map.polygon_angle_sum, 2 * std::numbers::pi, 1e-9);
}

// Point location in the tiling by the canonical octagon: every point of the disk has an image in
// the polygon, and no side pairing moves that image to another point inside (the tiles do not
// overlap).
TEST(FundamentalPolygon, EveryPointHasOneImageInThePolygon) {
  const TriangleMesh t = read_mesh(test::data_dir() / "double-torus.obj").mesh;
  const HyperbolicMap map = map_to_hyperbolic(SurfaceMesh(t), t.positions);
  ASSERT_EQ(map.status, FlowStatus::converged);
  std::vector<MobiusL> gens;
  for (const Mobius& g : map.generators) gens.push_back(g.cast<std::complex<long double>>());
  const FundamentalPolygon P = canonical_polygon(gens);
  ASSERT_TRUE(P.simple);
  ASSERT_EQ(P.corners.size(), 8u);
  // The polygon of the (centred) generators is the reported one, up to where its base point is.
  EXPECT_TRUE(contains(P, P.inside));
  const std::vector<std::complex<long double>> klein = klein_corners(P);
  ASSERT_EQ(klein.size(), P.corners.size());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  int located = 0;
  for (int i = 0; i < 300; ++i) {
    const std::complex<long double> z(0.97L * u(rng), 0.97L * u(rng));
    if (std::abs(z) >= 0.97L) continue;
    const std::optional<MobiusL> g = locate(P, z);
    ASSERT_TRUE(g.has_value());
    // The overload given the Klein corners walks the same tiles.
    const std::optional<MobiusL> gk = locate(P, klein, z);
    ASSERT_TRUE(gk.has_value());
    EXPECT_EQ(*gk, *g);
    EXPECT_EQ(contains_klein(klein, 2.0L * z / (1.0L + std::norm(z))), contains(P, z)) << z;
    const std::complex<long double> w = ((*g)(0, 0) * z + (*g)(0, 1)) / ((*g)(1, 0) * z + (*g)(1, 1));
    EXPECT_TRUE(contains(P, w)) << z;
    for (const MobiusL& T : P.pairing) {
      const std::complex<long double> v = (T(0, 0) * w + T(0, 1)) / (T(1, 0) * w + T(1, 1));
      EXPECT_FALSE(contains(P, v)) << z;
    }
    ++located;
  }
  EXPECT_GT(located, 200);
}

// The long-double polish of a converged H2 metric (flow/polish_metric.hpp): its residual,
// evaluated independently here from the returned lengths, falls far below double precision's
// 1e-13 while the lengths move by no more than the flow's own tolerance.
TEST(PolishMetric, HyperbolicResidualFallsBelowDoublePrecision) {
  const test::Uniformized u =
      test::hyperbolic_uniformization(read_mesh(test::data_dir() / "double-torus.obj").mesh, true);
  const SurfaceMesh& m = u.mesh;
  const FlowResult& r = u.flow;
  ASSERT_EQ(r.status, FlowStatus::converged);
  const VertexData<double> zero(static_cast<std::size_t>(m.num_vertices()), 0.0);
  const PolishedMetric p = polish_hyperbolic_metric(r.triangulation, r.structure, r.u, zero);
  EXPECT_GT(p.steps, 0);
  EXPECT_LT(p.max_error, p.initial_error);
  EXPECT_LT(p.max_error, 1e-15L);
  const SurfaceMesh& tri = r.triangulation;
  std::vector<long double> sum(static_cast<std::size_t>(tri.num_vertices()), 0);
  for (Face f : tri.faces()) {
    const Halfedge h[3] = {tri.halfedge(f), tri.next(tri.halfedge(f)), tri.next(tri.next(tri.halfedge(f)))};
    const long double l[3] = {p.lengths[SurfaceMesh::edge(h[0])], p.lengths[SurfaceMesh::edge(h[1])],
                              p.lengths[SurfaceMesh::edge(h[2])]};
    for (int k = 0; k < 3; ++k) {  // the angle at tail(h[k]), between l[k] and l[k + 2], by the cosine law
      const long double a = l[(k + 1) % 3], b = l[k], c = l[(k + 2) % 3];
      sum[static_cast<std::size_t>(tri.tail(h[k]).idx)] +=
          std::acos((std::cosh(b) * std::cosh(c) - std::cosh(a)) / (std::sinh(b) * std::sinh(c)));
    }
  }
  long double worst = 0;
  for (Vertex v : tri.vertices()) worst = std::max(worst, std::abs(2 * std::numbers::pi_v<long double> - sum[static_cast<std::size_t>(v.idx)]));
  EXPECT_LT(worst, 1e-14L);  // the cosine law is less accurate than the half-angle law
  for (Edge e : tri.edges()) EXPECT_NEAR(static_cast<double>(p.lengths[e]), r.lengths[e], 1e-10);
  // The lengths returned are those of the returned u, to the bit (the polish frees them across
  // its solves and makes them again after a rejected trial), by the same formula in long double:
  // l = 2 asinh(sqrt(2 eta) e^(u_i / 2) e^(u_j / 2)).
  ASSERT_EQ(p.u.size(), static_cast<std::size_t>(tri.num_vertices()));
  int mismatched = 0;
  for (Edge e : tri.edges()) {
    const Halfedge h = SurfaceMesh::halfedge(e);
    const long double lambda = std::sqrt(2.0L * static_cast<long double>(r.structure.eta[e])) *
                               std::exp(p.u[static_cast<std::size_t>(tri.tail(h).idx)] / 2) *
                               std::exp(p.u[static_cast<std::size_t>(tri.tip(h).idx)] / 2);
    mismatched += p.lengths[e] != 2.0L * std::asinh(lambda);
  }
  EXPECT_EQ(mismatched, 0);
  // One step allowed: the default's (up to 8) took no other that lowered the residual, and the
  // u and lengths are the same to the bit.
  const PolishedMetric one = polish_hyperbolic_metric(r.triangulation, r.structure, r.u, zero, 1);
  EXPECT_EQ(one.steps, 1);
  EXPECT_EQ(one.u, p.u);
  EXPECT_EQ(one.lengths.raw(), p.lengths.raw());
}

// The polish's residual (flow/polish_metric.cpp: half angles from the addition theorems, summed
// as the argument of a product) against closed forms, in long double, on wheels of right
// isosceles triangles (the right angle at the centre). In H2 with legs of sinh(a / 2) = lambda,
// cosh a = 1 + 2 lambda^2, the hypotenuse has sinh^2(c / 2) = 2 lambda^2 (1 + lambda^2)
// (Pythagoras: cosh c = cosh^2 a) and the other angles atan(1 / cosh a): lambda = 1/4 (every
// lambda at most 1/2: the addition theorems) and 3/4 (beyond: sinh of the half-lengths' sums),
// eta = lambda^2 / 2 exact in double. With four triangles the centre's angle sum is 2 pi and the
// largest residual is the rim's, pi - 2 atan(1 / cosh a). In E2 a centre of valence 300 (angle
// sum 150 pi: the product of its 300 factors turns through 37 whole turns, and its modulus,
// 2^150, is scaled back) has the residual 2 pi - 150 pi.
TEST(PolishMetric, ResidualMatchesClosedFormsOnWheels) {
  auto wheel = [](int n) {
    std::vector<Triangle> t;
    for (int i = 0; i < n; ++i) t.push_back({0, 1 + i, 1 + (i + 1) % n});
    return SurfaceMesh(n + 1, t);
  };
  auto structure = [](const SurfaceMesh& m, Geometry g, double leg_eta, double rim_eta) {
    ConformalStructure cs;
    cs.geometry = g;
    cs.scheme = Scheme::yamabe;
    cs.eps = VertexData<int>(static_cast<std::size_t>(m.num_vertices()), 0);
    cs.eta = EdgeData<double>(static_cast<std::size_t>(m.num_edges()), 0.0);
    for (Edge e : m.edges()) {
      const Halfedge h = SurfaceMesh::halfedge(e);
      cs.eta[e] = (m.tail(h).idx == 0 || m.tip(h).idx == 0) ? leg_eta : rim_eta;
    }
    return cs;
  };
  const long double eps = std::numeric_limits<long double>::epsilon();
  const long double kPi = std::numbers::pi_v<long double>;
  const SurfaceMesh four = wheel(4);
  const VertexData<double> zero(5, 0.0);
  for (const long double lambda : {0.25L, 0.75L}) {
    const long double l2 = lambda * lambda;
    const ConformalStructure cs =
        structure(four, Geometry::hyperbolic, static_cast<double>(l2 / 2),
                  static_cast<double>(l2 * (1 + l2)));
    ASSERT_EQ(static_cast<long double>(cs.eta[Edge(0)]) * 2, l2);  // exact
    const PolishedMetric p = polish_hyperbolic_metric(four, cs, zero, zero, 0);
    const long double expected = kPi - 2 * std::atan(1 / (1 + 2 * l2));
    EXPECT_NEAR(static_cast<double>(p.initial_error), static_cast<double>(expected), 1e-15);
    EXPECT_LT(std::abs(p.initial_error - expected), 32 * eps * 2 * kPi) << "lambda " << static_cast<double>(lambda);
    for (Edge e : four.edges()) {  // the lengths: 2 asinh(lambda)
      const long double leg = 2 * std::asinh(lambda), rim = 2 * std::asinh(std::sqrt(2 * l2 * (1 + l2)));
      const Halfedge h = SurfaceMesh::halfedge(e);
      const long double want = (four.tail(h).idx == 0 || four.tip(h).idx == 0) ? leg : rim;
      EXPECT_LT(std::abs(p.lengths[e] - want), 8 * eps * want) << e.idx;
    }
  }
  const SurfaceMesh big = wheel(300);
  const ConformalStructure flat = structure(big, Geometry::euclidean, 0.5, 1.0);  // legs 1, rims sqrt 2
  CurvatureTargets targets;
  targets.curvature = VertexData<double>(301, 0.0);
  targets.fixed = VertexData<char>(301, 0);
  targets.fixed_u = VertexData<double>(301, 0.0);
  const PolishedMetric q =
      polish_euclidean_metric(big, flat, VertexData<double>(301, 0.0), targets, -1, 0);
  EXPECT_LT(std::abs(q.initial_error - 148 * kPi), 1e-14L);
  // And on a wheel of 6 (three quarter turns), the centre's 2 kPi - 3 kPi, above the rim's kPi/2.
  const SurfaceMesh six = wheel(6);
  CurvatureTargets t6 = targets;
  t6.curvature = VertexData<double>(7, 0.0);
  t6.fixed = VertexData<char>(7, 0);
  t6.fixed_u = VertexData<double>(7, 0.0);
  const PolishedMetric q6 = polish_euclidean_metric(
      six, structure(six, Geometry::euclidean, 0.5, 1.0), VertexData<double>(7, 0.0), t6, -1, 0);
  EXPECT_LT(std::abs(q6.initial_error - kPi), 32 * eps * 2 * kPi);  // the centre: 2 kPi - 3 kPi
}

// The polish preconditioned by the flow's last factorization (FlowOptions::keep_factorization)
// solves its step by conjugate gradients and lands where the polish with its own factorization
// does: the same residual level, the same lengths to long double's rounding of the step. The
// wrong rows (a vertex missing) make it factorize instead.
TEST(PolishMetric, FlowFactorizationPreconditionsThePolish) {
  const TriangleMesh t = read_mesh(test::data_dir() / "double-torus.obj").mesh;
  const SurfaceMesh m(t);
  FlowOptions fo;
  fo.delaunay_flips = false;
  fo.tolerance = 1e-12;
  fo.keep_factorization = true;
  fo.share_input_triangulation = true;
  const FlowResult r = ricci_flow(m, edge_lengths(m, t.positions), Geometry::hyperbolic,
                                  Scheme::yamabe, flat_targets(m, false), fo);
  ASSERT_EQ(r.status, FlowStatus::converged);
  ASSERT_EQ(r.flips, 0);
  EXPECT_EQ(r.triangulation.num_faces(), 0);  // shared: the input mesh is the triangulation
  const SurfaceMesh& tri = m;
  ASSERT_TRUE(r.factorization);
  ASSERT_EQ(r.factorization_rows.size(), static_cast<std::size_t>(m.num_vertices()));
  const VertexData<double> zero(static_cast<std::size_t>(m.num_vertices()), 0.0);
  const PolishedMetric own = polish_hyperbolic_metric(tri, r.structure, r.u, zero);
  const PolishedMetric pre = polish_hyperbolic_metric(
      tri, r.structure, r.u, zero, 8, {r.factorization.get(), &r.factorization_rows, nullptr});
  EXPECT_EQ(own.krylov_iterations, 0);
  EXPECT_GT(pre.krylov_iterations, 0);
  EXPECT_LE(pre.krylov_iterations, 40);
  EXPECT_GT(pre.steps, 0);
  EXPECT_EQ(pre.initial_error, own.initial_error);
  EXPECT_LT(pre.max_error, 1e-15L);
  EXPECT_LT(pre.max_error, 100 * std::max(own.max_error, 1e-18L));
  long double worst = 0;
  for (Edge e : tri.edges())
    worst = std::max(worst, std::abs(pre.lengths[e] - own.lengths[e]) / own.lengths[e]);
  EXPECT_LT(worst, 1e-15L);
  // The flow's own Hessian, filled again at its final metric, is the one the polish assembles:
  // taken instead, the polish is the same to the bit, and lets go of it.
  ASSERT_TRUE(r.hessian);
  std::shared_ptr<const HessianAssembler> kept = r.hessian;
  {
    const MetricState final_state = evaluate_metric(tri, r.structure, r.u);
    HessianAssembler fresh(tri, r.factorization_rows, static_cast<int>(r.hessian->lower().rows()));
    fresh.fill(tri, final_state, Geometry::hyperbolic);
    ASSERT_EQ(fresh.lower().nonZeros(), r.hessian->lower().nonZeros());
    for (Eigen::Index k = 0; k < fresh.lower().nonZeros(); ++k)
      ASSERT_EQ(fresh.lower().valuePtr()[k], r.hessian->lower().valuePtr()[k]) << k;
  }
  const PolishedMetric reuse = polish_hyperbolic_metric(
      tri, r.structure, r.u, zero, 8, {r.factorization.get(), &r.factorization_rows, kept});
  EXPECT_EQ(reuse.krylov_iterations, pre.krylov_iterations);
  EXPECT_EQ(reuse.max_error, pre.max_error);
  for (Edge e : tri.edges()) ASSERT_EQ(reuse.lengths[e], pre.lengths[e]) << e.idx;
  // And the given Hessian is the one used: one filled at another metric (u + 0.01) moves the
  // polished lengths off those bits, still to within the rounding of a polish.
  {
    VertexData<double> other_u = r.u;
    for (double& x : other_u.raw()) x += 0.01;
    auto other = std::make_shared<HessianAssembler>(tri, r.factorization_rows,
                                                    static_cast<int>(kept->lower().rows()));
    other->fill(tri, evaluate_metric(tri, r.structure, other_u), Geometry::hyperbolic);
    const PolishedMetric off = polish_hyperbolic_metric(
        tri, r.structure, r.u, zero, 8, {r.factorization.get(), &r.factorization_rows, other});
    int moved = 0;
    long double gap = 0;
    for (Edge e : tri.edges()) {
      moved += off.lengths[e] != pre.lengths[e];
      gap = std::max(gap, std::abs(off.lengths[e] - pre.lengths[e]) / pre.lengths[e]);
    }
    EXPECT_GT(moved, 0);
    EXPECT_LT(gap, 1e-15L);
  }
  // Rows that are not the polish's: ignored, the polish factorizes.
  std::vector<int> rows = r.factorization_rows;
  rows.back() = -1;
  const PolishedMetric wrong = polish_hyperbolic_metric(tri, r.structure, r.u, zero, 8,
                                                        {r.factorization.get(), &rows, kept});
  EXPECT_EQ(wrong.krylov_iterations, 0);
  EXPECT_EQ(wrong.max_error, own.max_error);
  // Without keep_factorization the flow keeps none; without sharing it copies the mesh. The
  // metric is the same to the bit.
  fo.keep_factorization = false;
  fo.share_input_triangulation = false;
  const FlowResult plain = ricci_flow(m, edge_lengths(m, t.positions), Geometry::hyperbolic,
                                      Scheme::yamabe, flat_targets(m, false), fo);
  EXPECT_FALSE(plain.factorization);
  EXPECT_FALSE(plain.hessian);
  EXPECT_TRUE(plain.factorization_rows.empty());
  EXPECT_EQ(plain.triangulation.num_faces(), m.num_faces());
  EXPECT_EQ(plain.u.raw(), r.u.raw());
}

// Progress reports name the flow they come from.
TEST(HyperbolicMap, ProgressNamesThePhase) {
  const TriangleMesh t = read_mesh(test::data_dir() / "double-torus.obj").mesh;
  std::vector<std::string> phases;
  MapOptions o;
  o.progress = [&](const FlowProgress& p) { phases.push_back(p.phase); };
  const HyperbolicMap map = map_to_hyperbolic(SurfaceMesh(t), t.positions, o);
  ASSERT_EQ(map.status, FlowStatus::converged);
  ASSERT_FALSE(phases.empty());
  EXPECT_EQ(phases.front(), "H2, exact, no flips");
  EXPECT_EQ(static_cast<int>(phases.size()), map.newton_iterations);
}

TEST(HyperbolicMap, TracesAndSystoleInvariantUnderRigidMotionAndScale) {
  const TriangleMesh t = read_mesh(test::data_dir() / "double-torus.obj").mesh;
  const SurfaceMesh m(t);
  TriangleMesh moved = t;
  const Eigen::Matrix3d rot =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(-1, 2, 0.5).normalized()).toRotationMatrix();
  for (Vec3& p : moved.positions) p = 0.37 * (rot * p) + Vec3(3, 1, -2);
  const HyperbolicMap a = map_to_hyperbolic(m, t.positions);
  const HyperbolicMap b = map_to_hyperbolic(m, moved.positions);
  ASSERT_EQ(a.generators.size(), b.generators.size());
  for (std::size_t i = 0; i < a.generators.size(); ++i)
    EXPECT_NEAR(std::abs(a.generators[i].trace()), std::abs(b.generators[i].trace()),
                1e-9 * std::abs(a.generators[i].trace()));
  EXPECT_NEAR(a.systole, b.systole, 1e-9);
}

TEST(HyperbolicMap, SystoleAgreesAcrossTriangulations) {
  const TriangleMesh t = read_mesh(test::data_dir() / "double-torus.obj").mesh;
  const TriangleMesh fine = subdivide_midpoint(t);
  const HyperbolicMap a = map_to_hyperbolic(SurfaceMesh(t), t.positions);
  const HyperbolicMap b = map_to_hyperbolic(SurfaceMesh(fine), fine.positions);
  ASSERT_EQ(a.status, FlowStatus::converged);
  ASSERT_EQ(b.status, FlowStatus::converged);
  EXPECT_NEAR(a.systole / b.systole, 1, 1e-2);
}

TEST(HyperbolicMap, RefusesNonNegativeEulerCharacteristic) {
  const TriangleMesh t = test::torus(12, 8);
  EXPECT_THROW(map_to_hyperbolic(SurfaceMesh(t), t.positions), TopologyError);
}

TEST(HyperbolicMap, SurfacesWithBoundaryGetGeodesicBoundariesThroughTheDouble) {
  // A planar square with two square holes symmetric under the half-turn: a pair of pants
  // (chi = -1). Its hyperbolic metric has area 2 pi and the two holes equal geodesic lengths.
  const TriangleMesh m = test::square_with_two_holes();
  const SurfaceMesh mesh(m);
  const HyperbolicMap map = map_to_hyperbolic(mesh, m.positions);
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  EXPECT_TRUE(map.doubled);
  EXPECT_NEAR(map.hyperbolic_area, 2 * pi, 1e-8);
  EXPECT_LE(map.relation_error, 1e-8);
  ASSERT_EQ(map.boundary_lengths.size(), 3u);
  const std::vector<BoundaryLoop> loops = mesh.boundary_loops();
  std::vector<double> holes;
  for (std::size_t k = 0; k < loops.size(); ++k) {
    EXPECT_GT(map.boundary_lengths[k], 0);
    if (loops[k].vertices.size() < 40) holes.push_back(map.boundary_lengths[k]);
  }
  ASSERT_EQ(holes.size(), 2u);
  EXPECT_NEAR(holes[0], holes[1], 1e-8);
  // Faces on the chords split for the double are reassembled from their pieces. Only an ear (a
  // face whose three vertices are consecutive on one boundary) may come out inverted: on a
  // geodesic boundary its three vertices lie on one geodesic, a circular arc in the disk, so
  // its straight drawing is a sliver inverted by at most the arc's sagitta (area below 1e-3 of
  // the squared edge; measured 1.7e-4 here).
  int inverted = 0;
  for (Face f : mesh.faces()) {
    const auto vs = mesh.face_vertices(f);
    const Vec2 a = map.corner_uv[3 * f.idx], b = map.corner_uv[3 * f.idx + 1],
               c = map.corner_uv[3 * f.idx + 2];
    const double area2 = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    if (area2 > 0) continue;
    ++inverted;
    for (Vertex v : vs) EXPECT_TRUE(mesh.is_boundary(v)) << "face " << f.idx;
    EXPECT_LT(std::abs(area2), 1e-3 * (b - a).squaredNorm()) << "face " << f.idx;
  }
  EXPECT_EQ(inverted, map.distortion.flipped_faces);
  EXPECT_LE(inverted, 2);  // this mesh has two ears on its outer boundary
}

TEST(HyperbolicMap, PuncturedTorusHasAreaTwoPi) {
  TriangleMesh t = test::torus(24, 12);
  t.triangles.pop_back();
  const HyperbolicMap map = map_to_hyperbolic(SurfaceMesh(t), t.positions);
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  EXPECT_EQ(map.genus, 1);
  EXPECT_NEAR(map.hyperbolic_area, 2 * pi, 1e-8);
  EXPECT_EQ(map.boundary_lengths.size(), 1u);
}

TEST(HyperbolicMapShared, EveryClosedHigherGenusMesh) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  struct Case {
    const char* file;
    int genus;
    double relation;  // measured (canonical unless noted): conv. model 1.5e-17, double torus
                      // 1.1e-15, 3holes 6.0e-15, fertility 1.6e-10, botijo 2.2e-11, adis16480
                      // (genus 24, CAD needles; canonical system of loops, 384 bits) 2.4e-41
    bool polygon_domain;  // the canonical polygon is simple and holds the domain
    bool canonical;       // canonical a_i, b_i reported (else the loop generators)
  };
  for (const Case& c : {Case{"hyperbolic_convergence_model.obj", 2, 1e-8, true, true},
                        Case{"double-torus.obj", 2, 1e-8, true, true}, Case{"3holes.off", 3, 1e-8, true, true},
                        Case{"fertility.off", 4, 1e-8, true, true}, Case{"botijo.off", 5, 1e-8, true, true},
                        Case{"adis16480.stl", 24, 1e-8, false, true}}) {
    SCOPED_TRACE(c.file);
    const TriangleMesh t = read_mesh(dir / c.file).mesh;
    const SurfaceMesh m(t);
    const HyperbolicMap map = map_to_hyperbolic(m, t.positions);
    expect_uniformized(map, c.genus, c.relation);
    EXPECT_EQ(map.canonical, c.canonical);
    if (map.canonical) {
      // With 384-bit generators the canonical 4g-gon is located in 384 bits only.
      EXPECT_EQ(map.polygon.size(),
                map.precision == "384 bits" ? 0u : static_cast<std::size_t>(4 * c.genus));
      EXPECT_NEAR(map.polygon_angle_sum, 2 * pi, 1e-8);
      if (c.polygon_domain) {
        EXPECT_EQ(map.domain, "canonical_polygon");
      }
    }
    if (!map.used_flips) {
      EXPECT_EQ(map.distortion.flipped_faces, 0);
    } else {
      // adis16480 needs 13972 Delaunay flips. Its input faces are placed along their edges
      // followed through the flips (1212 faces were inverted with nearest lifts in the
      // tree-cotree domain), unfolded by the harmonic map (none inverted as a geodesic
      // triangle, 38 -> 35 as straight ones) and then repaired as straight triangles (35 -> 0,
      // at the price of 7 inverted as geodesic triangles).
      EXPECT_TRUE(map.tracked_edges);
      EXPECT_EQ(map.domain, "dirichlet");
      EXPECT_EQ(map.distortion.flipped_faces, 0);
      EXPECT_LE(map.geodesic_flipped_faces, 10);
      EXPECT_GT(map.untangled_vertices, 0);
      // Its canonical a_i, b_i come from a canonical system of loops built on the surface
      // (cut-and-paste of the tree-cotree relation reaches entries of e^227 to e^705), in 384 bits: the
      // generators' entries reach e^37 and the canonical 96-gon's corners lie up to 135 units
      // from the root, so the double-rounded generators do not hold the relation at all, the
      // 384-bit ones to 2.4e-41. Its angles sum to 2 pi, as one vertex cycle needs.
      EXPECT_EQ(map.precision, "384 bits");
      EXPECT_GT(map.relation_error_rounded, 1e-8);  // the double matrices cannot hold it
      EXPECT_TRUE(map.rounded_generators);
      EXPECT_EQ(map.generators_digits.size(), map.generators.size());
      EXPECT_GE(map.canonical_refinements, 1);  // the curves needed room
      EXPECT_GT(map.polygon_radius, 10);
      ASSERT_EQ(map.polygon_polar.size(), static_cast<std::size_t>(4 * c.genus));
      // Corner 1 is a_1(0): for a_1 = [[p, q], [conj q, conj p]], d(0, a_1(0)) = 2 log(|p| + |q|)
      // and its direction arg(q / conj p), from the generator's own (double) entries.
      const Mobius& a1 = map.generators[0];
      EXPECT_NEAR(map.polygon_polar[1][0], 2 * std::log(std::abs(a1(0, 0)) + std::abs(a1(0, 1))),
                  1e-9 * map.polygon_polar[1][0]);
      EXPECT_NEAR(std::remainder(map.polygon_polar[1][1] - std::arg(a1(0, 1) / std::conj(a1(0, 0))),
                                 2 * pi),
                  0, 1e-9);
      EXPECT_EQ(map.loop_generators.size(), map.generators.size());
      EXPECT_TRUE(map.canonical_failure.empty()) << map.canonical_failure;
      for (const Vec2& p : map.corner_uv) EXPECT_LT(p.norm(), 1 - 1e-8);
    }
  }
}

}  // namespace
}  // namespace ricci
