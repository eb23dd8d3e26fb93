// The inexact Newton machinery of the Ricci flow: the in-place Hessian (hessian_assembly.hpp)
// against the triplet assembly of metric_state.hpp, on triangulations with multi-edges and loops
// after flips; preconditioned conjugate gradients against a direct solve; the line search's
// Delaunay test against make_delaunay; and inexact Newton against exact Newton on real meshes
// (the same metric, with fewer factorizations).
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "ricci/flow/delaunay_flips.hpp"
#include "ricci/flow/hessian_assembly.hpp"
#include "ricci/flow/metric_state.hpp"
#include "ricci/flow/ricci_flow.hpp"
#include "ricci/flow/targets.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/linalg/conjugate_gradients.hpp"
#include "ricci/linalg/sparse_cholesky.hpp"
#include "ricci/mesh/io.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

// H restricted to row_of (the flow's unknowns), full, from the triplet assembly.
Eigen::SparseMatrix<double> restricted(const Eigen::SparseMatrix<double>& H,
                                       const std::vector<int>& row_of, int n) {
  std::vector<Eigen::Triplet<double>> t;
  for (int c = 0; c < H.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(H, c); it; ++it)
      if (row_of[it.row()] >= 0 && row_of[c] >= 0) t.emplace_back(row_of[it.row()], row_of[c], it.value());
  Eigen::SparseMatrix<double> R(n, n);
  R.setFromTriplets(t.begin(), t.end());
  return R;
}

void expect_same_hessian(const SurfaceMesh& mesh, const MetricState& state, Geometry g,
                         const std::vector<int>& row_of, int n) {
  const Eigen::SparseMatrix<double> R = restricted(curvature_hessian(mesh, state, g), row_of, n);
  HessianAssembler assembler(mesh, row_of, n);
  assembler.fill(mesh, state, g);
  const Eigen::SparseMatrix<double> lower_ref = R.triangularView<Eigen::Lower>();
  const double scale = R.norm();
  ASSERT_GT(scale, 0);
  EXPECT_LE((lower_ref - assembler.lower()).norm(), 1e-13 * scale);
  // Every stored entry lies on or below the diagonal, the diagonal first in its column.
  const auto& L = assembler.lower();
  for (int c = 0; c < L.outerSize(); ++c) {
    ASSERT_LT(L.outerIndexPtr()[c], L.outerIndexPtr()[c + 1]);
    EXPECT_EQ(L.innerIndexPtr()[L.outerIndexPtr()[c]], c);
    for (int k = L.outerIndexPtr()[c] + 1; k < L.outerIndexPtr()[c + 1]; ++k)
      EXPECT_GT(L.innerIndexPtr()[k], L.innerIndexPtr()[k - 1]);
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-1, 1);
  Eigen::VectorXd x(n), y;
  for (int i = 0; i < n; ++i) x[i] = d(rng);
  assembler.multiply(x, y);
  EXPECT_LE((y - R * x).lpNorm<Eigen::Infinity>(), 1e-12 * scale);
}

TEST(HessianAssembly, MatchesTheTripletHessianOnAFlippedTorusWithMultiEdgesAndLoops) {
  // toruscoarse-like: torus.obj's connectivity flipped at random until vertex pairs are joined
  // by several edges and some edges are loops; equilateral lengths keep any triangulation valid.
  SurfaceMesh mesh(read_mesh(test::data_dir() / "bob_small.ply").mesh);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> pick(0, mesh.num_edges() - 1);
  for (int k = 0; k < 20 * mesh.num_edges(); ++k) mesh.flip(Edge(pick(rng)));
  int multi = 0, loops = 0;
  std::set<std::pair<int, int>> pairs;
  for (Edge e : mesh.edges()) {
    const Halfedge h = SurfaceMesh::halfedge(e);
    const int a = mesh.tail(h).idx, b = mesh.tip(h).idx;
    if (a == b) ++loops;
    if (!pairs.insert({std::min(a, b), std::max(a, b)}).second) ++multi;
  }
  ASSERT_GT(multi, 0);
  const EdgeData<double> ones(static_cast<std::size_t>(mesh.num_edges()), 1.0);
  for (Geometry g : {Geometry::euclidean, Geometry::hyperbolic}) {
    const EdgeData<double> l = g == Geometry::euclidean ? ones : EdgeData<double>(ones.size(), 0.5);
    const StructureInit init = make_conformal_structure(mesh, l, g, Scheme::yamabe);
    VertexData<double> u = init.u;
    std::uniform_real_distribution<double> du(-0.05, 0.05);
    for (double& x : u.raw()) x += du(rng);
    const MetricState s = evaluate_metric(mesh, init.structure, u);
    std::vector<int> row_of(static_cast<std::size_t>(mesh.num_vertices()), -1);
    int n = 0;
    for (int v = 0; v < mesh.num_vertices(); ++v)
      if (v % 5 != 2) row_of[static_cast<std::size_t>(v)] = n++;  // some vertices held
    expect_same_hessian(mesh, s, g, row_of, n);
  }
  RecordProperty("loops", loops);
}

TEST(HessianAssembly, MatchesTheTripletHessianAfterDelaunayFlipsOnTheDoubleTorus) {
  const TriangleMesh tm = read_mesh(test::data_dir() / "double-torus.obj").mesh;
  SurfaceMesh mesh(tm);
  const CurvatureTargets targets = flat_targets(mesh, false);
  const EdgeData<double> l =
      initial_lengths(mesh, edge_lengths(mesh, tm.positions), Geometry::hyperbolic, targets);
  StructureInit init = make_conformal_structure(mesh, l, Geometry::hyperbolic, Scheme::yamabe);
  VertexData<double> u = init.u;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> du(-0.15, 0.15);
  for (double& x : u.raw()) x += du(rng);
  EXPECT_FALSE(is_delaunay(mesh, init.structure, u));
  const FlipResult flips = make_delaunay(mesh, init.structure, u, 1 << 20);
  EXPECT_GT(flips.flips, 10);
  EXPECT_TRUE(is_delaunay(mesh, init.structure, u));
  const MetricState s = evaluate_metric(mesh, init.structure, u);
  ASSERT_TRUE(s.valid());
  std::vector<int> row_of(static_cast<std::size_t>(mesh.num_vertices()));
  for (int v = 0; v < mesh.num_vertices(); ++v) row_of[static_cast<std::size_t>(v)] = v;
  expect_same_hessian(mesh, s, Geometry::hyperbolic, row_of, mesh.num_vertices());
}

TEST(ConjugateGradients, ConvergeToTheDirectSolutionWithAStalePreconditioner) {
  // The E2 Hessian at two metrics of the hemisphere (boundary held): M from the input metric,
  // A at a random u; PCG with M^-1 solves A x = b to the tolerance, in far fewer than n steps.
  const TriangleMesh tm = read_mesh(test::data_dir() / "hemisphere.obj").mesh;
  const SurfaceMesh mesh(tm);
  const StructureInit init = make_conformal_structure(mesh, edge_lengths(mesh, tm.positions),
                                                      Geometry::euclidean, Scheme::yamabe);
  std::vector<int> row_of(static_cast<std::size_t>(mesh.num_vertices()), -1);
  int n = 0;
  for (Vertex v : mesh.vertices())
    if (!mesh.is_boundary(v)) row_of[static_cast<std::size_t>(v.idx)] = n++;
  HessianAssembler M(mesh, row_of, n), A(mesh, row_of, n);
  M.fill(mesh, evaluate_metric(mesh, init.structure, init.u), Geometry::euclidean);
  VertexData<double> u = init.u;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> du(-0.2, 0.2);
  for (double& x : u.raw()) x += du(rng);
  const MetricState s = evaluate_metric(mesh, init.structure, u);
  ASSERT_TRUE(s.valid());
  A.fill(mesh, s, Geometry::euclidean);
  SparseCholesky chol_m, chol_a;
  ASSERT_TRUE(chol_m.factorize(M.lower()));
  ASSERT_TRUE(chol_a.factorize(A.lower()));
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) b[i] = std::sin(0.1 * i);
  const Eigen::VectorXd direct = chol_a.solve(b);
  auto multiply = [&](const Eigen::VectorXd& x, Eigen::VectorXd& y) { A.multiply(x, y); };
  Eigen::VectorXd x;
  const CgResult cg = preconditioned_cg(
      multiply, [&](const Eigen::VectorXd& r) { return chol_m.solve(r); }, b, 1e-12, 200, x);
  EXPECT_TRUE(cg.converged);
  EXPECT_LT(cg.iterations, 60);
  EXPECT_GT(cg.iterations, 2);  // M is not A: more than the exact preconditioner's one step
  EXPECT_LE((x - direct).lpNorm<Eigen::Infinity>(), 1e-8 * direct.lpNorm<Eigen::Infinity>());
  Eigen::VectorXd ax;
  A.multiply(x, ax);
  EXPECT_LE((ax - b).lpNorm<Eigen::Infinity>(), 1e-11);
  // The exact preconditioner: one iteration.
  const CgResult exact = preconditioned_cg(
      multiply, [&](const Eigen::VectorXd& r) { return chol_a.solve(r); }, b, 1e-10, 200, x);
  EXPECT_TRUE(exact.converged);
  EXPECT_EQ(exact.iterations, 1);
  // Not converged within the cap: says so.
  const CgResult capped = preconditioned_cg(
      multiply, [&](const Eigen::VectorXd& r) { return r; }, b, 1e-14, 3, x);
  EXPECT_FALSE(capped.converged);
  EXPECT_EQ(capped.iterations, 3);
}

struct Case {
  const char* file;
  Geometry geometry;
};

class InexactNewton : public ::testing::TestWithParam<Case> {};

TEST_P(InexactNewton, ReachesTheExactNewtonMetricWithFewerFactorizations) {
  const TriangleMesh tm = read_mesh(test::data_dir() / GetParam().file).mesh;
  const SurfaceMesh mesh(tm);
  const Geometry g = GetParam().geometry;
  const CurvatureTargets targets =
      g == Geometry::hyperbolic ? flat_targets(mesh, false) : uniform_targets(mesh);
  const EdgeData<double> l = edge_lengths(mesh, tm.positions);
  FlowOptions exact_options;
  exact_options.max_krylov = 0;
  const FlowResult exact = ricci_flow(mesh, l, g, Scheme::yamabe, targets, exact_options);
  const FlowResult inexact = ricci_flow(mesh, l, g, Scheme::yamabe, targets);
  ASSERT_EQ(exact.status, FlowStatus::converged) << exact.message;
  ASSERT_EQ(inexact.status, FlowStatus::converged) << inexact.message;
  EXPECT_EQ(exact.factorizations, exact.newton_iterations);
  EXPECT_EQ(exact.krylov_iterations, 0);
  EXPECT_LT(inexact.factorizations, exact.factorizations);
  EXPECT_GT(inexact.krylov_iterations, 0);
  EXPECT_LT(inexact.max_curvature_error, 1e-10);
  // One metric: the discrete uniformization is unique (up to the gauge, fixed alike).
  double du = 0;
  for (Vertex v : mesh.vertices()) du = std::max(du, std::abs(exact.u[v] - inexact.u[v]));
  EXPECT_LE(du, 1e-8);
}

INSTANTIATE_TEST_SUITE_P(RealMeshes, InexactNewton,
                         ::testing::Values(Case{"spot_lowres.obj", Geometry::euclidean},
                                           Case{"double-torus.obj", Geometry::hyperbolic},
                                           Case{"torus.obj", Geometry::euclidean}),
                         [](const auto& p) {
                           std::string n = p.param.file;
                           return n.substr(0, n.find_first_of("-_."));
                         });

}  // namespace
}  // namespace ricci
