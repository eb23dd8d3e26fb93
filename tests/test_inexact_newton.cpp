// The inexact Newton machinery of the Ricci flow: the in-place Hessian (hessian_assembly.hpp)
// against the triplet assembly of metric_state.hpp, on triangulations with multi-edges and loops
// after flips; preconditioned conjugate gradients against a direct solve; the line search's
// Delaunay test against make_delaunay; and inexact Newton against exact Newton on real meshes
// (the same metric, with fewer factorizations).
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <Eigen/SparseCholesky>

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <set>

#include "fixtures.hpp"
#include "ricci/error.hpp"
#include "ricci/flow/delaunay_flips.hpp"
#include "ricci/flow/hessian_assembly.hpp"
#include "ricci/flow/metric_state.hpp"
#include "ricci/flow/polish_metric.hpp"
#include "ricci/flow/ricci_flow.hpp"
#include "ricci/flow/targets.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/linalg/conjugate_gradients.hpp"
#include "ricci/linalg/minres.hpp"
#include "ricci/linalg/sparse_cholesky.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/subdivide.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

// H restricted to row_of (the flow's unknowns), full, from the triplet assembly.
Eigen::SparseMatrix<double> restricted(const Eigen::SparseMatrix<double>& H,
                                       const std::vector<int>& row_of, int n) {
  std::vector<Eigen::Triplet<double>> t;
  for (int c = 0; c < H.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(H, c); it; ++it)
      if (row_of[it.row()] >= 0 && row_of[c] >= 0)
        t.emplace_back(row_of[it.row()], row_of[c], it.value());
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
    EXPECT_FALSE(HessianAssembler(mesh, row_of, n).cotangent_path(s, g));  // the general path
    expect_same_hessian(mesh, s, g, row_of, n);
  }
  RecordProperty("loops", loops);
}

// Euclidean vertex scaling takes the cotangent-Laplacian path (hessian_assembly.hpp): against
// the triplet assembly of B_f = -(d theta / d l)(d l / d u) on the hemisphere (boundary edges,
// some vertices held, a smooth random u) and on real meshes from ../shared/meshes (a scan with
// slivers at its own metric, a face with its boundary); bitwise the same on one thread as on all. The flipped torus of the
// test above (multi-edges, loops) keeps the general path.
// Checks the cotangent path on `tm` (some vertices held) at a smooth conformal factor of the
// given amplitude (0: the input metric); `rng` draws the factor.
void check_cotangent_path(const TriangleMesh& tm, const char* name, double amplitude,
                          std::mt19937& rng) {
  std::uniform_real_distribution<double> du(-0.3, 0.3);
  SCOPED_TRACE(name);
  const SurfaceMesh mesh(tm);
  const StructureInit init = make_conformal_structure(
      mesh, edge_lengths(mesh, tm.positions), Geometry::euclidean, Scheme::yamabe);
  // A smooth conformal factor (random ones break the slivers' triangle inequalities).
  Eigen::Vector3d lo = tm.positions[0], hi = lo;
  for (const Vec3& p : tm.positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double a = amplitude * du(rng), b = amplitude * du(rng);
  VertexData<double> u = init.u;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const Vec3 q = (tm.positions[v] - lo).cwiseQuotient(hi - lo + Vec3::Constant(1e-300));
    u[Vertex(v)] += a * std::sin(3 * q.x()) * std::cos(2 * q.y()) + b * q.z();
  }
  const MetricState s = evaluate_metric(mesh, init.structure, u);
  ASSERT_TRUE(s.valid());
  std::vector<int> row_of(static_cast<std::size_t>(mesh.num_vertices()), -1);
  int n = 0;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (v % 7 != 3) row_of[static_cast<std::size_t>(v)] = n++;
  HessianAssembler assembler(mesh, row_of, n);
  EXPECT_TRUE(assembler.cotangent_path(s, Geometry::euclidean));
  EXPECT_FALSE(assembler.cotangent_path(s, Geometry::hyperbolic));
  assembler.fill(mesh, s, Geometry::euclidean);
  // Both against the cotangent Laplacian of the state's lengths in long double
  // (test::reference_cotangent): the path is as accurate as the general one.
  std::vector<Eigen::Triplet<double>> t;
  for (Face f : mesh.faces()) {
    std::array<Halfedge, 3> h;
    h[0] = mesh.halfedge(f);
    h[1] = mesh.next(h[0]);
    h[2] = mesh.next(h[1]);
    Lengths3 l;  // l[k]: the edge opposite corner k, along h[k+1]
    for (int k = 0; k < 3; ++k) l[k] = s.length[SurfaceMesh::edge(h[(k + 1) % 3])];
    for (int k = 0; k < 3; ++k) {  // corner k, opposite edge k, between corners k+1 and k+2
      const int i = row_of[static_cast<std::size_t>(mesh.tail(h[(k + 1) % 3]).idx)];
      const int j = row_of[static_cast<std::size_t>(mesh.tail(h[(k + 2) % 3]).idx)];
      const auto w = static_cast<double>(test::reference_cotangent(l, k) / 2);
      if (i >= 0) t.emplace_back(i, i, w);
      if (j >= 0) t.emplace_back(j, j, w);
      if (i >= 0 && j >= 0) t.emplace_back(std::max(i, j), std::min(i, j), -w);
    }
  }
  Eigen::SparseMatrix<double> ref(n, n);
  ref.setFromTriplets(t.begin(), t.end());
  const Eigen::SparseMatrix<double> general =
      Eigen::SparseMatrix<double>(
          restricted(curvature_hessian(mesh, s, Geometry::euclidean), row_of, n))
          .triangularView<Eigen::Lower>();
  const double scale = ref.norm(), err = (assembler.lower() - ref).norm(),
               general_err = (general - ref).norm();
  EXPECT_LE(err, 1e-15 * scale);  // the general path: 4e-14 on bunny_slivers
  EXPECT_LE(err, 2 * general_err + 1e-15 * scale) << general_err / scale;
  EXPECT_LE((assembler.lower() - general).norm(), 1e-12 * scale);
  ::testing::Test::RecordProperty(std::string(name) + "_relative_error", fmt::format("{:.2e}", err / scale));
  // H 1 = 0 (a common scale changes no angle): rows of unknowns whose neighbours are all
  // unknowns sum to zero up to rounding.
  Eigen::VectorXd y;
  assembler.multiply(Eigen::VectorXd::Ones(n), y);
  int interior = 0;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const int c = row_of[static_cast<std::size_t>(v)];
    bool all_unknowns = c >= 0;
    mesh.for_each_outgoing(Vertex(v), [&](Halfedge h) {
      all_unknowns = all_unknowns && row_of[static_cast<std::size_t>(mesh.tip(h).idx)] >= 0;
    });
    if (!all_unknowns) continue;
    ++interior;
    const double d = assembler.lower().valuePtr()[assembler.lower().outerIndexPtr()[c]];
    EXPECT_GT(d, 0);
    EXPECT_LE(std::abs(y[c]), 1e-12 * d) << "vertex " << v;
  }
  EXPECT_GT(interior, n / 10);
  const std::vector<double> all(assembler.lower().valuePtr(),
                                assembler.lower().valuePtr() + assembler.lower().nonZeros());
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    HessianAssembler serial(mesh, row_of, n);
    serial.fill(mesh, s, Geometry::euclidean);
    EXPECT_TRUE(std::equal(all.begin(), all.end(), serial.lower().valuePtr()));
  }
}

TEST(HessianAssembly, CotangentPathMatchesTheTripletHessian) {
  std::mt19937 rng(5);
  check_cotangent_path(read_mesh(test::data_dir() / "hemisphere.obj").mesh, "hemisphere", 1, rng);
  check_cotangent_path(subdivide_midpoint(read_mesh(test::data_dir() / "cat_head.obj").mesh, 2),
                       "cat_head", 1, rng);
}

TEST(HessianAssembly, CotangentPathOnRealMeshes) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  std::mt19937 rng(6);
  check_cotangent_path(read_mesh(dir / "bunny_slivers.off").mesh, "bunny_slivers", 0, rng);
  check_cotangent_path(read_mesh(dir / "face.obj").mesh, "face", 1, rng);
}

// evaluate_metric sums each curvature around its vertex (in parallel): against a serial scatter
// of the same angles over the faces, on a flipped torus with loops and multi-edges (E2, H2), on
// the hemisphere (boundary vertices) and with an unreferenced vertex; Gauss-Bonnet holds; the
// result is bitwise the same on one thread as on all, and into a state reused from a larger
// mesh. A vertex shrunk by u = -12 breaks exactly the triangles around it, which a reused state
// lists (and no stale entries).
TEST(MetricState, CurvatureAroundEachVertexMatchesTheFaceScatter) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> du(-0.05, 0.05);
  SurfaceMesh torus(read_mesh(test::data_dir() / "bob_small.ply").mesh);
  std::uniform_int_distribution<int> pick(0, torus.num_edges() - 1);
  for (int k = 0; k < 20 * torus.num_edges(); ++k) torus.flip(Edge(pick(rng)));
  const TriangleMesh hemi = read_mesh(test::data_dir() / "hemisphere.obj").mesh;
  TriangleMesh lonely = hemi;
  lonely.positions.push_back(Vec3(5, 5, 5));  // unreferenced
  const SurfaceMesh big(read_mesh(test::data_dir() / "double-torus.obj").mesh);
  struct Case {
    const SurfaceMesh* mesh;
    EdgeData<double> lengths;
    Geometry geometry;
  };
  const SurfaceMesh hemi_mesh(hemi), lonely_mesh(lonely);
  const EdgeData<double> ones(static_cast<std::size_t>(torus.num_edges()), 1.0);
  const std::vector<Case> cases = {
      {&torus, ones, Geometry::euclidean},
      {&torus, EdgeData<double>(ones.size(), 0.5), Geometry::hyperbolic},
      {&hemi_mesh, edge_lengths(hemi_mesh, hemi.positions), Geometry::euclidean},
      {&lonely_mesh, edge_lengths(lonely_mesh, lonely.positions), Geometry::euclidean}};
  for (const Case& c : cases) {
    const SurfaceMesh& m = *c.mesh;
    const StructureInit init = make_conformal_structure(m, c.lengths, c.geometry, Scheme::yamabe);
    VertexData<double> u = init.u;
    for (double& x : u.raw()) x += du(rng);
    const MetricState s = evaluate_metric(m, init.structure, u);
    ASSERT_TRUE(s.valid());
    std::vector<double> scatter(static_cast<std::size_t>(m.num_vertices()), 0.0);
    for (Vertex v : m.vertices())
      if (!m.is_isolated(v))
        scatter[v.idx] = m.is_boundary(v) ? std::numbers::pi : 2 * std::numbers::pi;
    for (Face f : m.faces()) {
      Halfedge h = m.halfedge(f);
      for (int k = 0; k < 3; ++k, h = m.next(h)) scatter[m.tail(h).idx] -= s.angle[m.corner(h)];
    }
    for (Vertex v : m.vertices()) EXPECT_NEAR(s.curvature[v], scatter[v.idx], 1e-13) << v.idx;
    EXPECT_LT(std::abs(gauss_bonnet_error(m, s.curvature, s.area, c.geometry)), 1e-10);
    MetricState one;
    {
      tbb::global_control serial(tbb::global_control::max_allowed_parallelism, 1);
      one = evaluate_metric(m, init.structure, u);
    }
    EXPECT_EQ(one.area, s.area);
    EXPECT_EQ(one.curvature.raw(), s.curvature.raw());
    MetricState reused =
        evaluate_metric(big,
                        make_conformal_structure(
                            big, EdgeData<double>(static_cast<std::size_t>(big.num_edges()), 1.0),
                            Geometry::euclidean, Scheme::yamabe)
                            .structure,
                        VertexData<double>(static_cast<std::size_t>(big.num_vertices()), 0.0));
    evaluate_metric(m, init.structure, u, reused);
    EXPECT_EQ(reused.area, s.area);
    EXPECT_EQ(reused.curvature.raw(), s.curvature.raw());
    EXPECT_EQ(reused.angle.raw(), s.angle.raw());
  }
  // Faces around a shrunk interior vertex of the hemisphere break the triangle inequality.
  const StructureInit init = make_conformal_structure(
      hemi_mesh, edge_lengths(hemi_mesh, hemi.positions), Geometry::euclidean, Scheme::yamabe);
  int v = 0;
  while (hemi_mesh.is_boundary(Vertex(v))) ++v;
  VertexData<double> u = init.u;
  u[Vertex(v)] -= 12;
  MetricState state = evaluate_metric(hemi_mesh, init.structure, init.u);
  ASSERT_TRUE(state.valid());
  evaluate_metric(hemi_mesh, init.structure, u, state);
  std::vector<int> around;
  hemi_mesh.for_each_outgoing(Vertex(v),
                              [&](Halfedge h) { around.push_back(hemi_mesh.face(h).idx); });
  std::sort(around.begin(), around.end());
  EXPECT_TRUE(state.invalid_edges.empty());
  EXPECT_EQ(state.invalid_faces, around);
  evaluate_metric(hemi_mesh, init.structure, init.u, state);
  EXPECT_TRUE(state.valid());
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

// The hemisphere with its E2 vertex-scaling structure, the interior vertices as unknowns.
struct Interior {
  SurfaceMesh mesh;
  StructureInit init;
  std::vector<int> row_of;
  int n = 0;
};

Interior hemisphere_interior() {
  const TriangleMesh tm = read_mesh(test::data_dir() / "hemisphere.obj").mesh;
  Interior h{SurfaceMesh(tm), {}, {}, 0};
  h.init = make_conformal_structure(h.mesh, edge_lengths(h.mesh, tm.positions), Geometry::euclidean,
                                    Scheme::yamabe);
  h.row_of.assign(static_cast<std::size_t>(h.mesh.num_vertices()), -1);
  for (Vertex v : h.mesh.vertices())
    if (!h.mesh.is_boundary(v)) h.row_of[static_cast<std::size_t>(v.idx)] = h.n++;
  return h;
}

TEST(ConjugateGradients, ConvergeToTheDirectSolutionWithAStalePreconditioner) {
  // The E2 Hessian at two metrics of the hemisphere (boundary held): M from the input metric,
  // A at a random u; PCG with M^-1 solves A x = b to the tolerance, in far fewer than n steps.
  const Interior h = hemisphere_interior();
  const auto& [mesh, init, row_of, n] = h;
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

TEST(Minres, SolvesAnIndefiniteSystemWithAPositiveDefinitePreconditioner) {
  // A = L - sigma I (L: the hemisphere's interior cotan Laplacian, sigma between two of its
  // eigenvalues, so A is indefinite), M = L + I: MINRES agrees with a direct LDL^T solve.
  const Interior h = hemisphere_interior();
  const auto& [mesh, init, row_of, n] = h;
  HessianAssembler L(mesh, row_of, n);
  L.fill(mesh, evaluate_metric(mesh, init.structure, init.u), Geometry::euclidean);
  Eigen::SparseMatrix<double> I(n, n);
  I.setIdentity();
  const double sigma = 0.37;  // well inside L's spectrum (diagonal entries are about 3.5)
  const Eigen::SparseMatrix<double> A = L.lower() - sigma * I, M = L.lower() + I;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt(A);
  ASSERT_EQ(ldlt.info(), Eigen::Success);
  SparseCholesky chol_m;
  ASSERT_TRUE(chol_m.factorize(M));
  SparseCholesky chol_a;
  EXPECT_FALSE(chol_a.factorize(A));  // indefinite: no Cholesky
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) b[i] = std::cos(0.3 * i);
  const Eigen::VectorXd direct = ldlt.solve(b);
  auto multiply = [&](const Eigen::VectorXd& x, Eigen::VectorXd& y) {
    L.multiply(x, y);
    y -= sigma * x;
  };
  Eigen::VectorXd x;
  const CgResult mr = preconditioned_minres(
      multiply, [&](const Eigen::VectorXd& r) { return chol_m.solve(r); }, b, 1e-11, 2000, x);
  EXPECT_TRUE(mr.converged);
  EXPECT_LT(mr.iterations, n / 2);
  EXPECT_LE((x - direct).lpNorm<Eigen::Infinity>(), 1e-6 * direct.lpNorm<Eigen::Infinity>());
  Eigen::VectorXd ax;
  multiply(x, ax);
  EXPECT_LE((ax - b).lpNorm<Eigen::Infinity>(), 1e-11);
  // Conjugate gradients are not made for this: A is not positive definite.
  const CgResult cg = preconditioned_cg(
      multiply, [&](const Eigen::VectorXd& r) { return chol_m.solve(r); }, b, 1e-11, 2000, x);
  EXPECT_FALSE(cg.converged && (x - direct).lpNorm<Eigen::Infinity>() < 1e-6);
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
      g == Geometry::euclidean ? uniform_targets(mesh) : flat_targets(mesh, false);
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
  EXPECT_NEAR(inexact.area, exact.area, 1e-9 * exact.area);
  // S2 metrics with these curvatures are unique only up to Mobius transformations (u moves
  // along them); in E2 and H2 the metric is unique (up to the gauge, fixed alike).
  if (g == Geometry::spherical) {
    EXPECT_NEAR(inexact.area, 4 * std::numbers::pi, 1e-9);
    return;
  }
  double du = 0;
  for (Vertex v : mesh.vertices()) du = std::max(du, std::abs(exact.u[v] - inexact.u[v]));
  EXPECT_LE(du, 1e-8);
}

// The TBB-parallel parts of a step (metric evaluation, Hessian fill, the Delaunay check) write
// per face and sum in face order, so the flow does not depend on the number of TBB threads: one
// and all of them give the same metric to the last bit. (CHOLMOD's BLAS threads are not varied.)
TEST(InexactNewton, TheMetricDoesNotDependOnTheTbbThreadCount) {
  if (tbb::info::default_concurrency() < 2)
    GTEST_SKIP() << "one hardware thread: nothing to compare";
  const TriangleMesh tm =
      subdivide_midpoint(read_mesh(test::data_dir() / "spot_lowres.obj").mesh, 2);  // 106k faces
  const SurfaceMesh mesh(tm);
  const EdgeData<double> l = edge_lengths(mesh, tm.positions);
  const CurvatureTargets targets = uniform_targets(mesh);
  FlowResult one;
  {
    tbb::global_control serial(tbb::global_control::max_allowed_parallelism, 1);
    one = ricci_flow(mesh, l, Geometry::euclidean, Scheme::yamabe, targets);
  }
  const FlowResult all = ricci_flow(mesh, l, Geometry::euclidean, Scheme::yamabe, targets);
  ASSERT_EQ(one.status, FlowStatus::converged) << one.message;
  ASSERT_EQ(all.status, FlowStatus::converged) << all.message;
  EXPECT_EQ(one.newton_iterations, all.newton_iterations);
  EXPECT_EQ(one.krylov_iterations, all.krylov_iterations);
  for (Vertex v : mesh.vertices()) ASSERT_EQ(one.u[v], all.u[v]) << "vertex " << v.idx;
  EXPECT_EQ(one.area, all.area);
}

// The factorization rounded to single precision once its step is solved (the default) only
// preconditions the later steps: in E2 (spot, 423k faces) and H2 (the double torus, 98k faces;
// smaller factors are solved sequentially and never rounded, as spot's at 106k faces)
// the flow reaches the metric of the unrounded one in as many Newton steps, with a handful of
// conjugate-gradient iterations more at most, and the factorization it keeps is the rounded one.
TEST(InexactNewton, SinglePrecisionPreconditionerReachesTheSameMetric) {
  for (const Case c : {Case{"spot_lowres.obj", Geometry::euclidean},
                       Case{"double-torus.obj", Geometry::hyperbolic}}) {
    SCOPED_TRACE(c.file);
    const int levels = c.geometry == Geometry::euclidean ? 3 : 2;
    const TriangleMesh tm = subdivide_midpoint(read_mesh(test::data_dir() / c.file).mesh, levels);
    const SurfaceMesh mesh(tm);
    const EdgeData<double> l = edge_lengths(mesh, tm.positions);
    const CurvatureTargets targets =
        c.geometry == Geometry::euclidean ? uniform_targets(mesh) : flat_targets(mesh, false);
    FlowOptions rounded_options, double_options;
    rounded_options.keep_factorization = double_options.keep_factorization = true;
    double_options.single_precision_preconditioner = false;
    const FlowResult rounded =
        ricci_flow(mesh, l, c.geometry, Scheme::yamabe, targets, rounded_options);
    const FlowResult plain = ricci_flow(mesh, l, c.geometry, Scheme::yamabe, targets, double_options);
    ASSERT_EQ(rounded.status, FlowStatus::converged) << rounded.message;
    ASSERT_EQ(plain.status, FlowStatus::converged) << plain.message;
    ASSERT_TRUE(rounded.factorization && plain.factorization);
    EXPECT_TRUE(rounded.factorization->single());
    EXPECT_FALSE(plain.factorization->single());
    EXPECT_EQ(rounded.newton_iterations, plain.newton_iterations);
    EXPECT_EQ(rounded.factorizations, plain.factorizations);
    EXPECT_LE(rounded.krylov_iterations, plain.krylov_iterations + 4);
    EXPECT_LT(rounded.max_curvature_error, 1e-10);
    double du = 0;
    for (Vertex v : mesh.vertices()) du = std::max(du, std::abs(rounded.u[v] - plain.u[v]));
    EXPECT_LE(du, 1e-8);
  }
}

INSTANTIATE_TEST_SUITE_P(RealMeshes, InexactNewton,
                         ::testing::Values(Case{"spot_lowres.obj", Geometry::euclidean},
                                           Case{"double-torus.obj", Geometry::hyperbolic},
                                           Case{"torus.obj", Geometry::euclidean},
                                           Case{"spot_lowres.obj", Geometry::spherical}),
                         [](const auto& p) {
                           std::string n = p.param.file;
                           return n.substr(0, n.find_first_of("-_.")) + "_" +
                                  to_string(p.param.geometry);
                         });

}  // namespace
}  // namespace ricci

namespace ricci {
namespace {

// The long-double polish of a Euclidean flow: from a converged double metric (residual about
// 1e-13) the residual evaluated in long double falls by orders of magnitude, the gauge vertex and
// fixed boundary vertices keep their u, and the long double metric rounds back to the double one.
TEST(EuclideanPolish, LongDoubleGoesBelowWhatDoubleReaches) {
  for (const char* file : {"spot_lowres.obj", "hemisphere.obj"}) {
    SCOPED_TRACE(file);
    const TriangleMesh tm = read_mesh(test::data_dir() / file).mesh;
    const SurfaceMesh mesh(tm);
    const bool closed = mesh.num_boundary_loops() == 0;
    const CurvatureTargets targets = closed ? uniform_targets(mesh) : flat_targets(mesh, true);
    FlowOptions o;
    o.tolerance = 1e-11;
    const FlowResult r = ricci_flow(mesh, edge_lengths(mesh, tm.positions), Geometry::euclidean,
                                    Scheme::yamabe, targets, o);
    ASSERT_EQ(r.status, FlowStatus::converged);
    EXPECT_EQ(r.precision, "double");
    const int held = closed ? 0 : -1;
    const PolishedMetric p =
        polish_euclidean_metric(r.triangulation, r.structure, r.u, targets, held);
    EXPECT_LT(p.initial_error, 1e-10L);
    EXPECT_LT(p.max_error, 1e-3L * p.initial_error);
    EXPECT_GE(p.steps, 1);
    for (Vertex v : mesh.vertices()) {
      const long double u = p.u[static_cast<std::size_t>(v.idx)];
      if (targets.fixed[v] || v.idx == held)
        EXPECT_EQ(u, static_cast<long double>(r.u[v]));
      else
        EXPECT_NEAR(static_cast<double>(u), r.u[v], 1e-9);
    }
  }
  EXPECT_THROW(
      polish_euclidean_metric(SurfaceMesh(read_mesh(test::data_dir() / "torus.obj").mesh),
                              ConformalStructure{}, VertexData<double>{}, CurvatureTargets{}, -1),
      InvalidInput);
}

}  // namespace
}  // namespace ricci

namespace ricci {
namespace {

// The flow-level fallback: a flat torus with a ring of needles of aspect 1e6 stalls in double
// (line search) and converges in long double, every free vertex and the held one within the
// tolerance; a flow that merely runs out of steps is not polished.
TEST(EuclideanPolish, TheFlowFallsBackOnlyWhenDoublePrecisionStalls) {
  TriangleMesh t = test::torus(24, 12);
  for (int i = 0; i < 24; ++i) {
    const Vec3 a = t.positions[static_cast<std::size_t>(i)],
               b = t.positions[static_cast<std::size_t>(24 + i)];
    t.positions[static_cast<std::size_t>(24 + i)] = a + 1e-6 * (b - a);
  }
  const SurfaceMesh mesh(t);
  const CurvatureTargets targets = flat_targets(mesh, false);
  FlowOptions o;
  o.delaunay_flips = false;
  const FlowResult r = ricci_flow(mesh, edge_lengths(mesh, t.positions), Geometry::euclidean,
                                  Scheme::yamabe, targets, o);
  ASSERT_EQ(r.status, FlowStatus::converged) << r.message;
  EXPECT_EQ(r.precision, "long double");
  EXPECT_NE(r.precision_note.find("stalled"), std::string::npos) << r.precision_note;
  EXPECT_LT(r.max_curvature_error, 1e-10);
  EXPECT_LT(r.residual_history.back(), 1e-10);
  EXPECT_GT(r.residual_history[r.residual_history.size() - 2], 1e-10);  // where double stopped

  const TriangleMesh spot = read_mesh(test::data_dir() / "spot_lowres.obj").mesh;
  const SurfaceMesh sm(spot);
  FlowOptions few;
  few.max_iterations = 3;
  const FlowResult s = ricci_flow(sm, edge_lengths(sm, spot.positions), Geometry::euclidean,
                                  Scheme::yamabe, uniform_targets(sm), few);
  EXPECT_EQ(s.status, FlowStatus::max_iterations);
  EXPECT_EQ(s.precision, "double");
}

}  // namespace
}  // namespace ricci
