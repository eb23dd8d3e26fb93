// The closed-form Ricci energy of Euclidean vertex scaling: Lobachevsky function against known
// values, gradient = K - Kbar by finite differences, convexity along lines, and the Newton
// solution as its minimizer.
#include "ricci/flow/ricci_energy.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "ricci/flow/metric_state.hpp"
#include "ricci/flow/ricci_flow.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/mesh/io.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

constexpr double pi = std::numbers::pi;

TEST(Lobachevsky, KnownValues) {
  // L(pi/6) = (3/2) L(pi/3); max of L at pi/6; L(pi/4) = Catalan's constant / 2; L(pi/2) = 0.
  const double catalan = 0.915965594177219015054603514932;
  EXPECT_NEAR(lobachevsky(pi / 4), catalan / 2, 1e-15);
  EXPECT_NEAR(lobachevsky(pi / 2), 0, 1e-15);
  EXPECT_NEAR(lobachevsky(pi / 6), 1.5 * lobachevsky(pi / 3), 1e-15);
  EXPECT_NEAR(lobachevsky(pi / 6), 0.507470803204827, 1e-14);  // Cl_2(pi/3) / 2
  EXPECT_NEAR(lobachevsky(-0.3), -lobachevsky(0.3), 1e-15);
  EXPECT_NEAR(lobachevsky(0.3 + pi), lobachevsky(0.3), 1e-14);
  // L'(x) = -log(2 sin x).
  for (double x : {0.1, 0.7, 1.3, 2.5}) {
    const double h = 1e-6;
    EXPECT_NEAR((lobachevsky(x + h) - lobachevsky(x - h)) / (2 * h), -std::log(2 * std::sin(x)),
                1e-8);
  }
}

struct EnergyCase {
  SurfaceMesh mesh;
  StructureInit init;
  CurvatureTargets targets;
};

EnergyCase hemisphere() {
  const ReadResult file = read_mesh(test::data_dir() / "hemisphere.obj");
  EnergyCase s{SurfaceMesh(file.mesh), {}, {}};
  s.init = make_conformal_structure(s.mesh, edge_lengths(s.mesh, file.mesh.positions),
                                    Geometry::euclidean, Scheme::yamabe);
  s.targets = flat_targets(s.mesh, false);
  return s;
}

TEST(RicciEnergy, GradientIsCurvatureError) {
  const EnergyCase s = hemisphere();
  std::mt19937 rng(3);
  std::normal_distribution<double> N(0, 0.05);
  VertexData<double> u = s.init.u;
  for (double& x : u.raw()) x += N(rng);
  const MetricState state = evaluate_metric(s.mesh, s.init.structure, u);
  ASSERT_TRUE(state.valid());
  // The energy is a sum of thousands of O(1) terms: a larger step keeps its rounding below the
  // central difference's O(h^2) error.
  const double h = 1e-4;
  for (int trial = 0; trial < 20; ++trial) {
    const Vertex v(static_cast<int>(rng() % static_cast<unsigned>(s.mesh.num_vertices())));
    VertexData<double> up = u, um = u;
    up[v] += h;
    um[v] -= h;
    const double fd = (euclidean_yamabe_energy(s.mesh, s.init.structure, up, s.targets.curvature) -
                       euclidean_yamabe_energy(s.mesh, s.init.structure, um, s.targets.curvature)) /
                      (2 * h);
    EXPECT_NEAR(fd, state.curvature[v] - s.targets.curvature[v], 1e-6) << "vertex " << v.idx;
  }
}

TEST(RicciEnergy, ConvexAlongLinesAndMinimalAtTheSolution) {
  const EnergyCase s = hemisphere();
  FlowOptions opt;
  opt.delaunay_flips = false;
  const FlowResult r = ricci_flow(
      s.mesh, edge_lengths(s.mesh, read_mesh(test::data_dir() / "hemisphere.obj").mesh.positions),
      Geometry::euclidean, Scheme::yamabe, s.targets, opt);
  ASSERT_EQ(r.status, FlowStatus::converged) << r.message;
  std::mt19937 rng(5);
  std::normal_distribution<double> N(0, 1);
  auto energy = [&](const VertexData<double>& u) {
    return euclidean_yamabe_energy(s.mesh, s.init.structure, u, s.targets.curvature);
  };
  const double e0 = energy(r.u);
  for (int trial = 0; trial < 5; ++trial) {
    VertexData<double> d(static_cast<std::size_t>(s.mesh.num_vertices()), 0.0);
    for (double& x : d.raw()) x = N(rng);
    double prev_slope = -1e300;
    double prev = 0;
    for (int k = -4; k <= 4; ++k) {
      VertexData<double> u = r.u;
      for (int i = 0; i < s.mesh.num_vertices(); ++i) u.raw()[i] += 0.002 * k * d.raw()[i];
      const double e = energy(u);
      EXPECT_GE(e, e0 - 1e-9);  // the solution minimizes E
      if (k > -4) {
        const double slope = e - prev;
        EXPECT_GE(slope, prev_slope - 1e-9);  // increasing differences: convex
        prev_slope = slope;
      }
      prev = e;
    }
  }
}

}  // namespace
}  // namespace ricci
