// The Hessian H = dK/du of every scheme x geometry (18 combinations) against central finite
// differences of the curvature, on a real mesh patch (hemisphere.obj, 2051 vertices) at a random
// u; symmetry; and the closed form of E2 Yamabe (cotangent Laplacian).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <tuple>

#include "ricci/flow/metric_state.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/mesh/io.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

struct Patch {
  SurfaceMesh mesh;
  EdgeData<double> lengths;
};

const Patch& hemisphere() {
  static const Patch patch = [] {
    const ReadResult file = read_mesh(test::data_dir() / "hemisphere.obj");
    Patch p{SurfaceMesh(file.mesh), {}};
    p.lengths = edge_lengths(p.mesh, file.mesh.positions);
    return p;
  }();
  return patch;
}

// Lengths scaled to a mean of `mean`: H2 and S2 need lengths in their own units (S2: perimeters
// below 2 pi).
EdgeData<double> scaled(const EdgeData<double>& l, double mean) {
  double sum = 0;
  for (double x : l.raw()) sum += x;
  EdgeData<double> out = l;
  for (double& x : out.raw()) x *= mean * static_cast<double>(l.size()) / sum;
  return out;
}

Eigen::VectorXd curvature_vector(const SurfaceMesh& m, const ConformalStructure& cs,
                                 const VertexData<double>& u) {
  const MetricState s = evaluate_metric(m, cs, u);
  EXPECT_TRUE(s.valid());
  return Eigen::Map<const Eigen::VectorXd>(s.curvature.raw().data(), m.num_vertices());
}

using Combo = std::tuple<Scheme, Geometry>;
class HessianFD : public ::testing::TestWithParam<Combo> {};

TEST_P(HessianFD, MatchesFiniteDifferencesAndIsSymmetric) {
  const auto [scheme, geometry] = GetParam();
  const Patch& p = hemisphere();
  ASSERT_GE(p.mesh.num_vertices(), 500);
  StructureOptions opt;
  if (scheme == Scheme::mixed) {
    opt.mixed_eps.resize(p.mesh.num_vertices());
    for (int i = 0; i < p.mesh.num_vertices(); ++i) opt.mixed_eps[i] = i % 3 - 1;
  }
  const EdgeData<double> l = scaled(p.lengths, geometry == Geometry::euclidean ? 1.0 : 0.1);
  const StructureInit init = make_conformal_structure(p.mesh, l, geometry, scheme, opt);

  // A random u near the initial one, where the metric is still valid.
  std::mt19937 rng(1234);
  std::normal_distribution<double> N(0.0, 1.0);
  VertexData<double> u = init.u;
  double sigma = 0.05;
  for (int attempt = 0; attempt < 10; ++attempt, sigma /= 2) {
    u = init.u;
    for (double& x : u.raw()) x += sigma * N(rng);
    if (evaluate_metric(p.mesh, init.structure, u).valid()) break;
  }
  const MetricState state = evaluate_metric(p.mesh, init.structure, u);
  ASSERT_TRUE(state.valid());
  const Eigen::SparseMatrix<double> H = curvature_hessian(p.mesh, state, geometry);

  // Symmetry, relative to the largest entry.
  const Eigen::SparseMatrix<double> asym = H - Eigen::SparseMatrix<double>(H.transpose());
  double hmax = 0, amax = 0;
  for (int k = 0; k < H.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(H, k); it; ++it)
      hmax = std::max(hmax, std::abs(it.value()));
  for (int k = 0; k < asym.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(asym, k); it; ++it)
      amax = std::max(amax, std::abs(it.value()));
  EXPECT_LE(amax, 1e-12 * hmax);

  // Central differences along random directions and along single coordinates.
  const int n = p.mesh.num_vertices();
  const double h = 1e-5;
  auto check = [&](const Eigen::VectorXd& d, const std::string& what) {
    VertexData<double> up = u, um = u;
    for (int i = 0; i < n; ++i) {
      up.raw()[i] += h * d[i];
      um.raw()[i] -= h * d[i];
    }
    const Eigen::VectorXd fd = (curvature_vector(p.mesh, init.structure, up) -
                                curvature_vector(p.mesh, init.structure, um)) /
                               (2 * h);
    const Eigen::VectorXd an = H * d;
    EXPECT_LE((an - fd).norm(), 1e-6 * an.norm()) << what;
  };
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd d(n);
    for (int i = 0; i < n; ++i) d[i] = N(rng);
    check(d, "random direction");
  }
  for (int trial = 0; trial < 5; ++trial) {
    const int j = static_cast<int>(rng() % static_cast<unsigned>(n));
    check(Eigen::VectorXd::Unit(n, j), "column " + std::to_string(j));
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllSchemesAllGeometries, HessianFD,
    ::testing::Combine(::testing::Values(Scheme::tangential, Scheme::thurston, Scheme::inversive,
                                         Scheme::yamabe, Scheme::virtual_radius, Scheme::mixed),
                       ::testing::Values(Geometry::euclidean, Geometry::hyperbolic,
                                         Geometry::spherical)),
    [](const auto& p) {
      return std::string(to_string(std::get<0>(p.param))) + "_" + to_string(std::get<1>(p.param));
    });

// Under vertex scaling the state keeps no length derivatives: the Hessian takes
// vertex_scaling_length_derivative(l), which must be edge_length()'s own value to the bit (the
// flow's steps then do not depend on which is stored). Schemes with circles keep them.
TEST(Hessian, VertexScalingDerivativesFollowFromTheLengths) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> eta(0.02, 0.15), u(-0.5, 0.5);  // S2: rho < 1
  for (const Geometry g : {Geometry::euclidean, Geometry::hyperbolic, Geometry::spherical})
    for (int trial = 0; trial < 1000; ++trial) {
      EdgeLength el;
      const double e = eta(rng), ui = u(rng), uj = u(rng);
      ASSERT_TRUE(edge_length(g, 0, 0, e, ui, uj, el)) << to_string(g);
      ASSERT_EQ(el.dl_dui, el.dl_duj) << to_string(g);
      ASSERT_EQ(vertex_scaling_length_derivative(g, el.l), el.dl_dui)
          << to_string(g) << " eta " << e << " u " << ui << " " << uj;
      // The metric evaluation's one-exponential length: the same bits.
      double l = 0;
      ASSERT_TRUE(vertex_scaling_edge_length(g, e, ui, uj, l));
      ASSERT_EQ(l, el.l) << to_string(g) << " eta " << e << " u " << ui << " " << uj;
    }
  // Both refuse alike: S2 beyond rho = 1, a non-positive eta, an overflowing factor; and both
  // accept e^{2 u_i} overflowing where the length does not (u = 400, -400: l = sqrt(0.2)).
  EdgeLength el;
  double l = 0;
  for (const Geometry g : {Geometry::euclidean, Geometry::hyperbolic, Geometry::spherical})
    for (const auto& [e, ui, uj] : {std::tuple{0.6, 0.0, 0.0}, std::tuple{-0.1, 0.0, 0.0},
                                     std::tuple{0.0, 0.0, 0.0}, std::tuple{0.1, 400.0, 400.0},
                                     std::tuple{0.1, 400.0, -400.0}}) {
      const bool expected = edge_length(g, 0, 0, e, ui, uj, el);
      EXPECT_EQ(vertex_scaling_edge_length(g, e, ui, uj, l), expected)
          << to_string(g) << " eta " << e << " u " << ui;
    }
  EXPECT_EQ(vertex_scaling_length_derivative(Geometry::euclidean, 3.0), 1.5);
  EXPECT_NEAR(vertex_scaling_length_derivative(Geometry::hyperbolic, 1.0), std::tanh(0.5), 1e-16);
  EXPECT_NEAR(vertex_scaling_length_derivative(Geometry::spherical, 1.0), std::tan(0.5), 1e-16);

  const Patch& p = hemisphere();
  for (const Scheme scheme : {Scheme::yamabe, Scheme::tangential, Scheme::mixed}) {
    StructureOptions opt;
    if (scheme == Scheme::mixed) opt.mixed_eps.assign(p.mesh.num_vertices(), 0);  // all scaling
    const StructureInit init =
        make_conformal_structure(p.mesh, p.lengths, Geometry::euclidean, scheme, opt);
    const MetricState s = evaluate_metric(p.mesh, init.structure, init.u);
    ASSERT_TRUE(s.valid());
    EXPECT_EQ(s.length.size(), static_cast<std::size_t>(p.mesh.num_edges()));
    EXPECT_EQ(s.length_derivative.size(),
              scheme == Scheme::tangential ? static_cast<std::size_t>(p.mesh.num_edges()) : 0u)
        << to_string(scheme);
  }
}

TEST(Hessian, EuclideanYamabeIsTheCotanLaplacian) {
  const Patch& p = hemisphere();
  const StructureInit init =
      make_conformal_structure(p.mesh, p.lengths, Geometry::euclidean, Scheme::yamabe);
  const MetricState s = evaluate_metric(p.mesh, init.structure, init.u);
  ASSERT_TRUE(s.valid());
  const Eigen::SparseMatrix<double> H = curvature_hessian(p.mesh, s, Geometry::euclidean);
  // w_ij = (cot of the angles opposite ij) / 2; H_ij = -w_ij, H_ii = sum_j w_ij.
  Eigen::VectorXd rowsum = H * Eigen::VectorXd::Ones(p.mesh.num_vertices());
  EXPECT_LE(rowsum.lpNorm<Eigen::Infinity>(), 1e-12);
  for (Edge e : p.mesh.edges()) {
    double w = 0;
    for (Halfedge h : {SurfaceMesh::halfedge(e), SurfaceMesh::twin(SurfaceMesh::halfedge(e))})
      if (!p.mesh.is_boundary(h)) w += 0.5 / std::tan(s.angle[p.mesh.corner(p.mesh.prev(h))]);
    const Halfedge h = SurfaceMesh::halfedge(e);
    EXPECT_NEAR(H.coeff(p.mesh.tail(h).idx, p.mesh.tip(h).idx), -w, 1e-12 * (1 + std::abs(w)));
  }
}

}  // namespace
}  // namespace ricci
