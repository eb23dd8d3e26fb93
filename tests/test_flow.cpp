// Newton's method for the discrete Ricci flow: targets reached to 1e-10, Gauss-Bonnet with the
// area term, hyperbolic and spherical areas from Gauss-Bonnet, invariance under rigid motion and
// scale, refusal of impossible targets, and flips rescuing meshes with slivers.
#include "ricci/flow/ricci_flow.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numbers>

#include "fixtures.hpp"
#include "ricci/error.hpp"
#include "ricci/flow/delaunay_flips.hpp"
#include "ricci/flow/metric_state.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/mesh/io.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

constexpr double pi = std::numbers::pi;

struct Loaded {
  TriangleMesh raw;
  SurfaceMesh mesh;
  EdgeData<double> lengths;
};

Loaded load(const std::filesystem::path& path) {
  Loaded l{read_mesh(path).mesh, {}, {}};
  l.mesh = SurfaceMesh(l.raw);
  l.lengths = edge_lengths(l.mesh, l.raw.positions);
  return l;
}

double max_error(const FlowResult& r, const CurvatureTargets& t, const SurfaceMesh& m) {
  double e = 0;
  for (Vertex v : m.vertices())
    if (!t.fixed[v] && !m.is_isolated(v))
      e = std::max(e, std::abs(t.curvature[v] - r.curvature[v]));
  return e;
}

// sum K + e * area = 2 pi chi, the result's own check and recomputed from its curvatures.
void expect_gauss_bonnet(const FlowResult& r, Geometry g) {
  EXPECT_NEAR(r.gauss_bonnet_error, 0, 1e-9 * (1 + r.area));
  double sum = 0;
  for (double k : r.curvature.raw()) sum += k;
  EXPECT_NEAR(sum + curvature_sign(g) * r.area, 2 * pi * r.triangulation.euler_characteristic(),
              1e-9 * (1 + r.area));
}

class AllSchemesEuclidean : public ::testing::TestWithParam<Scheme> {};

TEST_P(AllSchemesEuclidean, ReachesFlatFixedBoundaryAndUniformTargets) {
  const Scheme scheme = GetParam();
  {
    const Loaded disk = load(test::data_dir() / "cat_head.obj");
    const CurvatureTargets t = flat_targets(disk.mesh, true);
    const FlowResult r = ricci_flow(disk.mesh, disk.lengths, Geometry::euclidean, scheme, t);
    ASSERT_EQ(r.status, FlowStatus::converged) << r.message;
    EXPECT_LT(max_error(r, t, disk.mesh), 1e-10);
    EXPECT_LE(r.newton_iterations, 30);
    expect_gauss_bonnet(r, Geometry::euclidean);
  }
  {
    const Loaded sphere = load(test::data_dir() / "spot_lowres.obj");
    const CurvatureTargets t = uniform_targets(sphere.mesh);
    const FlowResult r = ricci_flow(sphere.mesh, sphere.lengths, Geometry::euclidean, scheme, t);
    ASSERT_EQ(r.status, FlowStatus::converged) << r.message;
    EXPECT_LT(max_error(r, t, sphere.mesh), 1e-10);
    EXPECT_LE(r.newton_iterations, 30);
    for (Vertex v : sphere.mesh.vertices()) EXPECT_NEAR(r.curvature[v], 4 * pi / 829, 1e-10);
    expect_gauss_bonnet(r, Geometry::euclidean);
  }
}

INSTANTIATE_TEST_SUITE_P(Flow, AllSchemesEuclidean,
                         ::testing::Values(Scheme::tangential, Scheme::thurston, Scheme::inversive,
                                           Scheme::yamabe, Scheme::virtual_radius, Scheme::mixed),
                         [](const auto& p) { return std::string(to_string(p.param)); });

TEST(Flow, FixedBoundaryKeepsBoundaryLengths) {
  const Loaded disk = load(test::data_dir() / "hemisphere.obj");
  const FlowResult r = ricci_flow(disk.mesh, disk.lengths, Geometry::euclidean, Scheme::yamabe,
                                  flat_targets(disk.mesh, true));
  ASSERT_EQ(r.status, FlowStatus::converged) << r.message;
  // Boundary edges are never flipped, so they keep their indices and lengths.
  for (Edge e : r.triangulation.edges()) {
    if (r.triangulation.is_boundary(e)) {
      EXPECT_NEAR(r.lengths[e], disk.lengths[e], 1e-12);
    }
  }
}

TEST(Flow, HyperbolicAreaIsMinusTwoPiChi) {
  const Loaded g2 = load(test::data_dir() / "double-torus.obj");
  const CurvatureTargets t = flat_targets(g2.mesh, false);
  const EdgeData<double> start = initial_lengths(g2.mesh, g2.lengths, Geometry::hyperbolic, t);
  const FlowResult r = ricci_flow(g2.mesh, start, Geometry::hyperbolic, Scheme::yamabe, t);
  ASSERT_EQ(r.status, FlowStatus::converged) << r.message;
  EXPECT_LT(r.max_curvature_error, 1e-10);
  EXPECT_NEAR(r.area / (-2 * pi * g2.mesh.euler_characteristic()), 1.0, 1e-9);
  expect_gauss_bonnet(r, Geometry::hyperbolic);
}

TEST(Flow, SphericalMetricIsTheRoundUnitSphere) {
  const Loaded g0 = load(test::data_dir() / "spot_lowres.obj");
  const CurvatureTargets t = flat_targets(g0.mesh, false);
  const EdgeData<double> start = initial_lengths(g0.mesh, g0.lengths, Geometry::spherical, t);
  const FlowResult r = ricci_flow(g0.mesh, start, Geometry::spherical, Scheme::yamabe, t);
  ASSERT_EQ(r.status, FlowStatus::converged) << r.message;
  EXPECT_LT(r.max_curvature_error, 1e-10);
  EXPECT_NEAR(r.area, 4 * pi, 1e-9 * 4 * pi);
  expect_gauss_bonnet(r, Geometry::spherical);
}

// ricci_flow consuming its lengths (the rvalue overload, which frees them once the start's
// structure is made, so that they are not beside the factorization): the same flow to the bit
// in E2, in H2 (whose start is made from them and freed too) and through the S2 start, and the
// lengths are gone afterwards. Also with a solver failure's path not taken: the Newton steps'
// state, freed across each solve, is evaluated again before anything reads it.
TEST(Flow, ConsumedLengthsGiveTheSameFlow) {
  struct Case {
    const char* file;
    Geometry geometry;
    bool fixed_boundary;
  };
  for (const Case c : {Case{"hemisphere.obj", Geometry::euclidean, false},
                       Case{"cat_head.obj", Geometry::euclidean, true},
                       Case{"double-torus.obj", Geometry::hyperbolic, false},
                       Case{"spot_lowres.obj", Geometry::spherical, false}}) {
    SCOPED_TRACE(c.file);
    const Loaded m = load(test::data_dir() / c.file);
    const CurvatureTargets t = c.geometry == Geometry::euclidean
                                   ? flat_targets(m.mesh, c.fixed_boundary)
                                   : flat_targets(m.mesh, false);
    const EdgeData<double> start = c.geometry == Geometry::spherical
                                       ? initial_lengths(m.mesh, m.lengths, c.geometry, t)
                                       : m.lengths;
    FlowOptions fo;
    fo.max_krylov = 8;  // chord steps by conjugate gradients as well as factorizations
    const FlowResult kept = ricci_flow(m.mesh, start, c.geometry, Scheme::yamabe, t, fo);
    EdgeData<double> consumed = start;
    const FlowResult r = ricci_flow(m.mesh, std::move(consumed), c.geometry, Scheme::yamabe, t, fo);
    ASSERT_EQ(kept.status, FlowStatus::converged) << kept.message;
    EXPECT_EQ(consumed.size(), 0u);
    EXPECT_EQ(r.status, kept.status);
    EXPECT_EQ(r.newton_iterations, kept.newton_iterations);
    EXPECT_EQ(r.krylov_iterations, kept.krylov_iterations);
    EXPECT_EQ(r.flips, kept.flips);
    EXPECT_EQ(r.u.raw(), kept.u.raw());
    EXPECT_EQ(r.lengths.raw(), kept.lengths.raw());
    EXPECT_EQ(r.curvature.raw(), kept.curvature.raw());
    EXPECT_EQ(r.area, kept.area);
    // And the flow is right: its metric evaluated here again reaches the targets.
    const SurfaceMesh& tri = result_triangulation(r, m.mesh);
    const MetricState again = evaluate_metric(tri, r.structure, r.u);
    ASSERT_TRUE(again.valid());
    double worst = 0;
    for (Vertex v : tri.vertices())
      if (!t.fixed[v] && !tri.is_isolated(v))
        worst = std::max(worst, std::abs(t.curvature[v] - again.curvature[v]));
    EXPECT_LT(worst, 1e-10);
    expect_gauss_bonnet(r, c.geometry);
  }
}

// share_input_triangulation through the S2 start (an E2 flow with flips, then S2 on its
// triangulation): the result's triangulation is left empty only when it is the caller's mesh;
// where the E2 start flipped, it is the flipped one, as without sharing. Same metric either way.
TEST(Flow, SharedTriangulationThroughTheSphericalStart) {
  const Loaded g0 = load(test::data_dir() / "spot_lowres.obj");
  const CurvatureTargets t = flat_targets(g0.mesh, false);
  const EdgeData<double> start = initial_lengths(g0.mesh, g0.lengths, Geometry::spherical, t);
  FlowOptions shared;
  shared.share_input_triangulation = true;
  const FlowResult a = ricci_flow(g0.mesh, start, Geometry::spherical, Scheme::yamabe, t);
  const FlowResult b = ricci_flow(g0.mesh, start, Geometry::spherical, Scheme::yamabe, t, shared);
  ASSERT_EQ(a.status, FlowStatus::converged) << a.message;
  ASSERT_EQ(b.status, FlowStatus::converged) << b.message;
  EXPECT_EQ(a.flips, b.flips);
  EXPECT_EQ(a.u.raw(), b.u.raw());
  const SurfaceMesh& tri = result_triangulation(b, g0.mesh);
  if (b.flips == 0) {
    EXPECT_EQ(b.triangulation.num_faces(), 0);
  }
  ASSERT_EQ(tri.num_faces(), a.triangulation.num_faces());
  for (Face f : tri.faces()) EXPECT_EQ(tri.face_vertices(f), a.triangulation.face_vertices(f));
}

TEST(Flow, InvariantUnderRigidMotionAndScale) {
  Loaded a = load(test::data_dir() / "spot_lowres.obj");
  TriangleMesh moved = a.raw;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  const double scale = 3.5;
  for (Vec3& p : moved.positions) p = scale * (R * p) + Vec3(10, -4, 2);
  const EdgeData<double> lb = edge_lengths(a.mesh, moved.positions);
  const CurvatureTargets t = uniform_targets(a.mesh);
  const FlowResult ra = ricci_flow(a.mesh, a.lengths, Geometry::euclidean, Scheme::yamabe, t);
  const FlowResult rb = ricci_flow(a.mesh, lb, Geometry::euclidean, Scheme::yamabe, t);
  ASSERT_EQ(ra.status, FlowStatus::converged);
  ASSERT_EQ(rb.status, FlowStatus::converged);
  ASSERT_EQ(ra.flips, rb.flips);
  for (Edge e : ra.triangulation.edges())
    EXPECT_NEAR(rb.lengths[e] / (scale * ra.lengths[e]), 1.0, 1e-9);
}

TEST(Flow, RefusesImpossibleTargets) {
  const SurfaceMesh sphere(test::tetrahedron());
  CurvatureTargets t = uniform_targets(sphere);
  t.curvature[Vertex(0)] += 0.1;  // sum is now 4 pi + 0.1
  try {
    check_targets(sphere, t, Geometry::euclidean);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("Gauss-Bonnet"), std::string::npos) << e.what();
  }
  t = uniform_targets(sphere);
  t.curvature[Vertex(2)] = 2 * pi;
  try {
    check_targets(sphere, t, Geometry::euclidean);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("vertices 2"), std::string::npos) << e.what();
  }
  // No hyperbolic metric on a sphere with curvature 0, no spherical one on a torus.
  EXPECT_THROW(check_targets(sphere, flat_targets(sphere, false), Geometry::hyperbolic),
               InvalidInput);
  const SurfaceMesh torus(test::torus(6, 5));
  EXPECT_THROW(check_targets(torus, flat_targets(torus, false), Geometry::spherical), InvalidInput);
  EXPECT_NO_THROW(check_targets(torus, flat_targets(torus, false), Geometry::euclidean));
  // A disk has no hyperbolic or spherical metric with zero curvature: zero area, refused even
  // when rounding makes the sum a hair off.
  const SurfaceMesh disk(test::grid(4, 4));
  EXPECT_THROW(check_targets(disk, flat_targets(disk, false), Geometry::spherical), InvalidInput);
  EXPECT_THROW(check_targets(disk, flat_targets(disk, false), Geometry::hyperbolic), InvalidInput);
  // Gauss-Bonnet off by 1e-8 on 4 vertices cannot be reached to 1e-10 per vertex: refused.
  t = uniform_targets(sphere);
  t.curvature[Vertex(1)] += 1e-8;
  EXPECT_THROW(check_targets(sphere, t, Geometry::euclidean), InvalidInput);
}

TEST(Flow, RefusesSeveralComponents) {
  TriangleMesh two = test::tetrahedron();
  const int n = two.num_vertices();
  for (const Vec3& p : test::tetrahedron().positions) two.positions.push_back(p + Vec3(5, 0, 0));
  for (Triangle t : test::tetrahedron().triangles)
    two.triangles.push_back({t[0] + n, t[1] + n, t[2] + n});
  const SurfaceMesh m(two);
  try {
    ricci_flow(m, edge_lengths(m, two.positions), Geometry::euclidean, Scheme::yamabe,
               uniform_targets(m));
    FAIL();
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("2 connected components"), std::string::npos) << e.what();
  }
}

TEST(Flow, ReportsProgressAndResidualHistory) {
  const Loaded disk = load(test::data_dir() / "cat_head.obj");
  FlowOptions opt;
  std::vector<double> seen;
  opt.progress = [&](const FlowProgress& p) { seen.push_back(p.max_error); };
  const FlowResult r = ricci_flow(disk.mesh, disk.lengths, Geometry::euclidean, Scheme::yamabe,
                                  flat_targets(disk.mesh, true), opt);
  ASSERT_EQ(r.status, FlowStatus::converged);
  ASSERT_EQ(seen.size(), static_cast<std::size_t>(r.newton_iterations));
  ASSERT_EQ(r.residual_history.size(), seen.size() + 1);
  for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], r.residual_history[i]);
  // Newton converges quadratically at the end.
  const auto& h = r.residual_history;
  EXPECT_LT(h[h.size() - 2], h[h.size() - 3] * h[h.size() - 3] * 1e3);
}

// Without flips the flow must fail and say why; with them it must converge. The failed flow
// reports the metric at the u it returns (its line search evaluates trials in place and must
// restore the state when none is accepted): curvatures, area and lengths are those of
// evaluate_metric there, to the bit.
void expect_flips_rescue(const Loaded& m, Scheme scheme, const CurvatureTargets& t,
                         const char* reason) {
  FlowOptions no_flips;
  no_flips.delaunay_flips = false;
  no_flips.max_iterations = 30;
  const FlowResult without =
      ricci_flow(m.mesh, m.lengths, Geometry::euclidean, scheme, t, no_flips);
  EXPECT_NE(without.status, FlowStatus::converged);
  EXPECT_FALSE(without.message.empty());
  if (without.status == FlowStatus::line_search_failed) {
    EXPECT_NE(without.message.find(reason), std::string::npos) << without.message;
  }
  const MetricState at_u = evaluate_metric(without.triangulation, without.structure, without.u);
  ASSERT_TRUE(at_u.valid());
  EXPECT_EQ(without.curvature.raw(), at_u.curvature.raw());
  EXPECT_EQ(without.area, at_u.area);
  for (Edge e : without.triangulation.edges()) ASSERT_EQ(without.lengths[e], at_u.length[e]);
  double worst = 0;
  for (Vertex v : m.mesh.vertices())
    if (!t.fixed[v]) worst = std::max(worst, std::abs(t.curvature[v] - at_u.curvature[v]));
  EXPECT_EQ(without.max_curvature_error, worst);
  const FlowResult with = ricci_flow(m.mesh, m.lengths, Geometry::euclidean, scheme, t);
  ASSERT_EQ(with.status, FlowStatus::converged) << with.message;
  EXPECT_GT(with.flips, 0);
  EXPECT_LT(with.max_curvature_error, 1e-10);
}

TEST(FlowShared, SliversNeedFlips) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  const Loaded camel = load(dir / "camelhead.off");
  expect_flips_rescue(camel, Scheme::yamabe, flat_targets(camel.mesh, false),
                      "triangle inequality");
}

TEST(FlowShared, InversiveDistanceNeedsPowerFlips) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  const Loaded mp = load(dir / "maxplanck_25k.off");
  expect_flips_rescue(mp, Scheme::inversive, uniform_targets(mp.mesh),
                      "the residual did not decrease");
}

}  // namespace
}  // namespace ricci

namespace ricci {
namespace {

class PowerFlips : public ::testing::TestWithParam<Geometry> {};

TEST_P(PowerFlips, AreIsometric) {
  // An inversive-distance structure on a mesh with obtuse triangles has negative edge weights;
  // flipping them must not change any curvature or the area, in every geometry.
  const Geometry g = GetParam();
  const Loaded m = load(test::data_dir() / "spot_lowres.obj");
  const CurvatureTargets t = flat_targets(m.mesh, false);
  // S2 needs lengths scaled to the sphere; H2 takes the Euclidean ones (no target area here).
  const EdgeData<double> l = initial_lengths(m.mesh, m.lengths, g, t);
  StructureInit init = make_conformal_structure(m.mesh, l, g, Scheme::inversive);
  const MetricState before = evaluate_metric(m.mesh, init.structure, init.u);
  ASSERT_TRUE(before.valid());
  SurfaceMesh tri = m.mesh;
  const FlipResult f = make_power_delaunay(tri, init.structure, init.u, 100000);
  EXPECT_GT(f.flips, 0);
  EXPECT_TRUE(f.complete);
  const MetricState after = evaluate_metric(tri, init.structure, init.u);
  ASSERT_TRUE(after.valid());
  for (Vertex v : m.mesh.vertices()) EXPECT_NEAR(after.curvature[v], before.curvature[v], 1e-10);
  EXPECT_NEAR(after.area, before.area, 1e-11 * before.area);
  // Every interior edge now has a non-negative weight: the Hessian's off-diagonal is <= 0.
  const Eigen::SparseMatrix<double> H = curvature_hessian(tri, after, g);
  for (int c = 0; c < H.outerSize(); ++c) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(H, c); it; ++it) {
      if (it.row() != it.col()) {
        EXPECT_LE(it.value(), 1e-10);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Flips, PowerFlips,
                         ::testing::Values(Geometry::euclidean, Geometry::hyperbolic,
                                           Geometry::spherical),
                         [](const auto& p) { return std::string(to_string(p.param)); });

TEST(Flips, PtolemyFlipOfACyclicQuadIsTheEuclideanDiagonal) {
  // Four points on the unit circle: the quad is cyclic, so at u = 0 both diagonals are Delaunay
  // and Ptolemy's length is the Euclidean one.
  TriangleMesh quad;
  const double a[4] = {0.0, 1.2, 2.9, 4.4};
  for (double t : a) quad.positions.emplace_back(std::cos(t), std::sin(t), 0.0);
  quad.triangles = {{0, 1, 2}, {0, 2, 3}};
  const SurfaceMesh mesh(quad);
  const EdgeData<double> l = edge_lengths(mesh, quad.positions);
  StructureInit init = make_conformal_structure(mesh, l, Geometry::euclidean, Scheme::yamabe);
  // Shrink at vertex 1: its angle grows and edge (0, 2) is no longer Delaunay.
  VertexData<double> u = init.u;
  u[Vertex(1)] = -0.2;
  SurfaceMesh tri = mesh;
  const FlipResult f = make_delaunay(tri, init.structure, u, 10);
  ASSERT_EQ(f.flips, 1);
  // The new edge joins 1 and 3; with u_1 = -0.2 its length is e^(-0.1) |p1 - p3| (Ptolemy on the
  // cyclic quad, then scaling).
  Edge diagonal;
  for (Edge e : tri.edges())
    if (!tri.is_boundary(e)) diagonal = e;
  const MetricState s = evaluate_metric(tri, init.structure, u);
  EXPECT_NEAR(s.length[diagonal], std::exp(-0.1) * (quad.positions[1] - quad.positions[3]).norm(),
              1e-14);
}

}  // namespace
}  // namespace ricci

#include "ricci/mesh/subdivide.hpp"

namespace ricci {
namespace {

TEST(Flow, GaugeVertexDoesNotCollectGaussBonnetRounding) {
  // 106k faces: the rounding of sum K = 2 pi chi over 53k vertices is ~1e-11; held at one vertex
  // it would dominate the error, spread evenly it is invisible.
  const TriangleMesh fine =
      subdivide_midpoint(read_mesh(test::data_dir() / "spot_lowres.obj").mesh, 3);
  const SurfaceMesh mesh(fine);
  const CurvatureTargets t = uniform_targets(mesh);
  const FlowResult r =
      ricci_flow(mesh, edge_lengths(mesh, fine.positions), Geometry::euclidean, Scheme::yamabe, t);
  ASSERT_EQ(r.status, FlowStatus::converged) << r.message;
  EXPECT_LE(r.newton_iterations, 8);
  double worst = 0;
  for (Vertex v : mesh.vertices())
    worst = std::max(worst, std::abs(t.curvature[v] - r.curvature[v]));
  EXPECT_LT(worst, 1e-11);
}

}  // namespace
}  // namespace ricci
