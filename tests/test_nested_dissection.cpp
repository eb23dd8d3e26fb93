// Nested dissection orders: a permutation on any graph (grids, meshes, several components,
// isolated and dense vertices, cliques, paths, the empty graph), independent of the number of
// threads, and fill-reducing: the nonzeros of the Cholesky factor, counted here by a symbolic
// elimination of our own, are within the O(n log n) of nested dissection on a grid (George 1973)
// and well below the banded order's n sqrt(n); on a real mesh's Hessian, fewer than AMD's
// (CHOLMOD's count), while on a scan (horse) AMD's is smaller and kept; SparseCholesky solves with
// either, and its automatic choice keeps the cheaper.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "ricci/error.hpp"
#include "ricci/linalg/nested_dissection.hpp"
#include "ricci/linalg/sparse_cholesky.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/subdivide.hpp"
#include "ricci/mesh/surface_mesh.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

using Eigen::SparseMatrix;
using Triplets = std::vector<Eigen::Triplet<double>>;

// The graph Laplacian of the edges plus I: symmetric positive definite, the edges' pattern.
SparseMatrix<double> laplacian(int n, const std::vector<std::pair<int, int>>& edges) {
  Triplets t;
  for (int v = 0; v < n; ++v) t.emplace_back(v, v, 1.0);
  for (auto [a, b] : edges) {
    t.emplace_back(a, b, -1.0);
    t.emplace_back(b, a, -1.0);
    t.emplace_back(a, a, 1.0);
    t.emplace_back(b, b, 1.0);
  }
  SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

std::vector<std::pair<int, int>> grid_edges(int w, int h, int first = 0) {
  std::vector<std::pair<int, int>> e;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int v = first + x + w * y;
      if (x + 1 < w) e.emplace_back(v, v + 1);
      if (y + 1 < h) e.emplace_back(v, v + w);
    }
  return e;
}

std::vector<std::pair<int, int>> mesh_edges(const SurfaceMesh& m) {
  std::vector<std::pair<int, int>> e;
  for (Edge edge : m.edges()) {
    const Halfedge h = SurfaceMesh::halfedge(edge);
    e.emplace_back(m.tail(h).idx, m.tip(h).idx);
  }
  return e;
}

void expect_permutation(const std::vector<int>& p, int n) {
  ASSERT_EQ(static_cast<int>(p.size()), n);
  std::vector<int> seen(n, 0);
  for (int v : p) {
    ASSERT_GE(v, 0);
    ASSERT_LT(v, n);
    ++seen[v];
  }
  for (int v = 0; v < n; ++v) ASSERT_EQ(seen[v], 1) << "vertex " << v;
}

// nnz(L) (diagonal included) of the Cholesky factor of a matrix with A's pattern eliminated in
// the order p, by symbolic elimination: the pattern of column j of L is A's below the diagonal
// in column j together with those of the columns whose first off-diagonal row is j (their
// parent in the elimination tree is j), less j.
double factor_nonzeros(const SparseMatrix<double>& A, const std::vector<int>& p) {
  const int n = static_cast<int>(A.rows());
  std::vector<int> position(n);
  for (int k = 0; k < n; ++k) position[p[k]] = k;
  std::vector<std::vector<int>> column(n), children(n);
  for (int j = 0; j < A.outerSize(); ++j)
    for (SparseMatrix<double>::InnerIterator it(A, j); it; ++it) {
      const int a = position[it.row()], b = position[j];
      if (a > b) column[b].push_back(a);
    }
  double nnz = 0;
  std::vector<int> mark(n, -1);
  for (int j = 0; j < n; ++j) {
    std::vector<int> rows;
    mark[j] = j;
    for (int r : column[j])
      if (mark[r] != j) mark[r] = j, rows.push_back(r);
    for (int c : children[j])
      for (int r : column[c])
        if (mark[r] != j) mark[r] = j, rows.push_back(r);
    for (int c : children[j]) column[c] = {};
    column[j] = rows;
    nnz += 1.0 + static_cast<double>(rows.size());
    if (!rows.empty()) children[*std::min_element(rows.begin(), rows.end())].push_back(j);
  }
  return nnz;
}

TEST(NestedDissection, IsAPermutationOnAssortedGraphs) {
  // Two grids, a path, a clique, isolated vertices, and a hub joined to everything (dense).
  std::vector<std::pair<int, int>> e = grid_edges(40, 30);
  for (auto ab : grid_edges(7, 100, 1200)) e.push_back(ab);
  const int path = 1900, clique = 2400, isolated = 2440, hub = 2500, n = 2501;
  for (int v = path; v + 1 < clique; ++v) e.emplace_back(v, v + 1);
  for (int a = clique; a < isolated; ++a)
    for (int b = a + 1; b < isolated; ++b) e.emplace_back(a, b);
  for (int v = 0; v < hub; v += 3) e.emplace_back(v, hub);
  const SparseMatrix<double> A = laplacian(n, e);
  for (const NestedDissectionOptions& o :
       {NestedDissectionOptions{}, NestedDissectionOptions{1, 0.1, 0},
        NestedDissectionOptions{200, 0.45, 3}}) {
    const std::vector<int> p = nested_dissection_order(A, o);
    expect_permutation(p, n);
    EXPECT_EQ(p.back(), hub);  // the dense vertex goes last
  }
  // Only one triangle stored, and a 64-bit index type: the same order.
  const SparseMatrix<double> lower = A.triangularView<Eigen::Lower>();
  const SparseMatrix<double, Eigen::ColMajor, long> wide = lower;
  EXPECT_EQ(nested_dissection_order(lower), nested_dissection_order(A));
  EXPECT_EQ(nested_dissection_order(wide), nested_dissection_order(A));

  EXPECT_TRUE(nested_dissection_order(SparseMatrix<double>(0, 0)).empty());
  std::vector<std::pair<int, int>> k100;  // every vertex dense (degree 99 > 64)
  for (int a = 0; a < 100; ++a)
    for (int b = a + 1; b < 100; ++b) k100.emplace_back(a, b);
  expect_permutation(nested_dissection_order(laplacian(100, k100)), 100);
  expect_permutation(nested_dissection_order(laplacian(1, {})), 1);
  expect_permutation(nested_dissection_order(laplacian(5000, {})), 5000);  // no edges at all
}

TEST(NestedDissection, RejectsBadInput) {
  EXPECT_THROW(nested_dissection_order(SparseMatrix<double>(3, 4)), InvalidInput);
  EXPECT_THROW(nested_dissection_order(laplacian(4, {}), {0, 0.3, 1}), InvalidInput);
  EXPECT_THROW(nested_dissection_order(laplacian(4, {}), {16, 0.5, 1}), InvalidInput);
  EXPECT_THROW(nested_dissection_order(laplacian(4, {}), {16, 0.3, -1}), InvalidInput);
  EXPECT_THROW(nested_dissection_order(std::vector<int>{}, {}), InvalidInput);
  EXPECT_THROW(nested_dissection_order({0, 1, 1}, {5}), InvalidInput);     // out of range
  EXPECT_THROW(nested_dissection_order({0, 1, 2}, {0, 0}), InvalidInput);  // self-loop
  EXPECT_THROW(nested_dissection_order({0, 2, 1}, {1, 0}), InvalidInput);  // does not end at 2
  // Decreasing, then rising to adjncy's size: refused before vertex 0's entries are read (they
  // would run past adjncy's end).
  EXPECT_THROW(nested_dissection_order({0, 5, 1}, {1}), InvalidInput);
  EXPECT_THROW(nested_dissection_order(laplacian(4, {}), {16, 0.05, 1}), InvalidInput);
  EXPECT_TRUE(nested_dissection_order({0}, {}).empty());
  // One-sided: 0 lists 2, which lists 1 (found by fuzz_order: searches from different roots then
  // reached different vertices, and the order had holes).
  EXPECT_THROW(nested_dissection_order({0, 1, 2, 3}, {2, 2, 1}), InvalidInput);
  EXPECT_EQ(nested_dissection_order({0, 1, 2}, {1, 0}).size(), 2u);
}

TEST(NestedDissection, GridFillIsNLogN) {
  // George's nested dissection of a k x k grid: nnz(L) ~ (31/8) n log2 n; the banded (natural)
  // order fills the band, about n k.
  for (int k : {64, 181}) {
    const int n = k * k;
    const SparseMatrix<double> A = laplacian(n, grid_edges(k, k));
    const std::vector<int> p = nested_dissection_order(A);
    expect_permutation(p, n);
    std::vector<int> natural(n);
    std::iota(natural.begin(), natural.end(), 0);
    const double nd = factor_nonzeros(A, p), band = factor_nonzeros(A, natural);
    const double nlogn = n * std::log2(static_cast<double>(n));
    EXPECT_NEAR(band, static_cast<double>(n) * k, 0.05 * n * k);  // the counter's own check
    EXPECT_LT(nd, 4.0 * nlogn) << k;
    EXPECT_LT(nd, (k < 100 ? 0.6 : 0.35) * band) << k;
  }
}

TEST(NestedDissection, SameOrderOnOneThreadAndOnAll) {
  const SparseMatrix<double> A = laplacian(300 * 250, grid_edges(300, 250));
  std::vector<int> one;
  {
    tbb::global_control serial(tbb::global_control::max_allowed_parallelism, 1);
    one = nested_dissection_order(A);
  }
  EXPECT_EQ(one, nested_dissection_order(A));
}

TEST(NestedDissection, RealMeshFillBelowAmd) {
  // The spot mesh subdivided three times (52.9k vertices), a closed genus-0 surface.
  const TriangleMesh spot =
      subdivide_midpoint(read_mesh((test::data_dir() / "spot_lowres.obj").string()).mesh, 3);
  const SurfaceMesh mesh(spot);
  const int n = mesh.num_vertices();
  const SparseMatrix<double> A = laplacian(n, mesh_edges(mesh));
  const std::vector<int> p = nested_dissection_order(A);
  expect_permutation(p, n);
  const double nd = factor_nonzeros(A, p);
  EXPECT_LT(nd, 4.0 * n * std::log2(static_cast<double>(n)));

  SparseCholesky dissected(Ordering::nested_dissection), amd(Ordering::amd), automatic;
  dissected.analyze(A);
  amd.analyze(A);
  automatic.analyze(A);
  EXPECT_EQ(dissected.ordering_used(), Ordering::nested_dissection);
  EXPECT_EQ(amd.ordering_used(), Ordering::amd);
  if (std::string(SparseCholesky::backend()) != "cholmod")
    GTEST_SKIP() << "needs the CHOLMOD backend";
  EXPECT_EQ(automatic.ordering_used(), Ordering::nested_dissection);
  EXPECT_EQ(automatic.orderings_analyzed(), 2);  // below kDissectionFirstRows: both raced
  // CHOLMOD's count (after its postorder, which keeps the fill) agrees with ours.
  EXPECT_NEAR(dissected.factor_nonzeros(), nd, 1e-9 * nd);
  EXPECT_LT(dissected.factor_nonzeros(), 0.95 * amd.factor_nonzeros());
  EXPECT_LT(dissected.factorization_flops(), 0.8 * amd.factorization_flops());

  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  Eigen::VectorXd b(n);
  for (double& x : b) x = g(rng);
  ASSERT_TRUE(dissected.factorize(A));
  ASSERT_TRUE(amd.factorize(A));
  const Eigen::VectorXd x = dissected.solve(b);
  EXPECT_LT((A * x - b).norm(), 1e-12 * b.norm());
  EXPECT_LT((x - amd.solve(b)).norm(), 1e-10 * x.norm());
}

// A scan (horse, 48k vertices, irregular): level structures are poor separators there, the
// dissection's factor is larger than AMD's, and the automatic choice keeps AMD, whose factor
// then solves the system.
TEST(NestedDissection, IrregularScanKeepsAmd) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  if (std::string(SparseCholesky::backend()) != "cholmod")
    GTEST_SKIP() << "needs the CHOLMOD backend";
  const SurfaceMesh mesh(read_mesh((dir / "horse.ply").string()).mesh);
  const int n = mesh.num_vertices();
  const SparseMatrix<double> A = laplacian(n, mesh_edges(mesh));
  expect_permutation(nested_dissection_order(A), n);
  SparseCholesky dissected(Ordering::nested_dissection), amd(Ordering::amd), automatic;
  dissected.analyze(A);
  amd.analyze(A);
  automatic.analyze(A);
  EXPECT_GT(dissected.factor_nonzeros(), 1.1 * amd.factor_nonzeros());
  EXPECT_GT(dissected.factorization_flops(), amd.factorization_flops());
  EXPECT_EQ(automatic.ordering_used(), Ordering::amd);
  EXPECT_EQ(automatic.factor_nonzeros(), amd.factor_nonzeros());
  ASSERT_TRUE(automatic.factorize(A));
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  EXPECT_LT((A * automatic.solve(b) - b).norm(), 1e-12 * b.norm());
}

// Above kDissectionFirstRows the dissection is analyzed first, and AMD only where the
// dissection's flops exceed kPlanarDissectionFlops n^1.5. The automatic analysis of the mesh's
// Laplacian, done three times (as of patterns after flips), is checked against both forced
// ones; `planar`: the dissection passes the test (and is kept). Returns the forced analyses'
// flops, dissection and AMD.
std::pair<double, double> expect_large_analysis(const SurfaceMesh& mesh, bool planar) {
  const int n = mesh.num_vertices();
  EXPECT_GE(n, SparseCholesky::kDissectionFirstRows);
  const SparseMatrix<double> A = laplacian(n, mesh_edges(mesh));
  SparseCholesky dissected(Ordering::nested_dissection), amd(Ordering::amd), automatic;
  dissected.analyze(A);
  amd.analyze(A);
  EXPECT_EQ(dissected.orderings_analyzed(), 1);
  EXPECT_EQ(amd.orderings_analyzed(), 1);
  const double bound =
      SparseCholesky::kPlanarDissectionFlops * n * std::sqrt(static_cast<double>(n));
  EXPECT_EQ(dissected.factorization_flops() <= bound, planar);
  const SparseCholesky& kept = planar ? dissected : amd;
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  for (int pass = 0; pass < 3; ++pass) {
    automatic.analyze(A);
    // The dissection alone where it passed; both where it did not: the dissection first, then
    // (AMD having been kept) the two raced.
    EXPECT_EQ(automatic.orderings_analyzed(), planar ? 1 : 2) << pass;
    EXPECT_EQ(automatic.raced(), !planar && pass > 0) << pass;
    EXPECT_EQ(automatic.ordering_used(), kept.ordering_used()) << pass;
    EXPECT_EQ(automatic.factorization_flops(), kept.factorization_flops()) << pass;
    EXPECT_EQ(automatic.factor_nonzeros(), kept.factor_nonzeros()) << pass;
    EXPECT_TRUE(automatic.factorize(A));
    EXPECT_LT((A * automatic.solve(b) - b).norm(), 1e-12 * b.norm()) << pass;
  }
  return {dissected.factorization_flops(), amd.factorization_flops()};
}

// The spot mesh subdivided four times (212k vertices): the dissection passes, and AMD would
// indeed need more flops.
TEST(NestedDissection, LargeRegularMeshSkipsAmd) {
  if (std::string(SparseCholesky::backend()) != "cholmod")
    GTEST_SKIP() << "needs the CHOLMOD backend";
  const SurfaceMesh mesh(
      subdivide_midpoint(read_mesh((test::data_dir() / "spot_lowres.obj").string()).mesh, 4));
  const auto [dissection, amd] = expect_large_analysis(mesh, true);
  EXPECT_LT(dissection, 0.8 * amd);
}

// A CAD mesh (turbineblade, 99.5k vertices of needle triangles): the dissection fails the test,
// AMD is tried and kept, needing less than half its flops.
TEST(NestedDissection, LargeCadMeshTriesAmdAfterTheDissection) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  if (std::string(SparseCholesky::backend()) != "cholmod")
    GTEST_SKIP() << "needs the CHOLMOD backend";
  const SurfaceMesh mesh(read_mesh((dir / "turbineblade.ply").string()).mesh);
  const auto [dissection, amd] = expect_large_analysis(mesh, false);
  EXPECT_LT(amd, 0.5 * dissection);
}

TEST(NestedDissection, AutomaticKeepsTheCheaperAnalysis) {
  if (std::string(SparseCholesky::backend()) != "cholmod")
    GTEST_SKIP() << "needs the CHOLMOD backend";
  // A random graph of degree about 6 has no small separators; a grid has. Whichever ordering's
  // factorization needs fewer flops is kept; on the grid that is the dissection.
  std::mt19937 rng(11);
  const int n = 5000;
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<std::pair<int, int>> e;
  for (int v = 0; v < n; ++v)
    for (int k = 0; k < 3; ++k)
      if (const int w = pick(rng); w != v) e.emplace_back(v, w);
  for (const SparseMatrix<double>& A : {laplacian(n, e), laplacian(100 * 100, grid_edges(100, 100)),
                                        laplacian(60 * 60, grid_edges(60, 60))}) {
    SparseCholesky dissected(Ordering::nested_dissection), amd(Ordering::amd), automatic;
    dissected.analyze(A);
    amd.analyze(A);
    automatic.analyze(A);
    EXPECT_GT(dissected.factorization_flops(), 0.0);
    EXPECT_GT(amd.factorization_flops(), 0.0);
    if (A.rows() < SparseCholesky::kNestedDissectionMinRows) {
      EXPECT_EQ(automatic.ordering_used(), Ordering::amd);  // small: AMD alone
      continue;
    }
    const bool dissection_cheaper = dissected.factorization_flops() <= amd.factorization_flops();
    if (A.rows() == 10000) {
      EXPECT_TRUE(dissection_cheaper);
    }
    const SparseCholesky& kept = dissection_cheaper ? dissected : amd;
    EXPECT_EQ(automatic.ordering_used(), kept.ordering_used()) << A.rows();
    EXPECT_EQ(automatic.orderings_analyzed(), 2);  // below kDissectionFirstRows: both raced
    EXPECT_TRUE(automatic.raced());
    EXPECT_EQ(automatic.factorization_flops(), kept.factorization_flops());
    EXPECT_EQ(automatic.factor_nonzeros(), kept.factor_nonzeros());
    ASSERT_TRUE(automatic.factorize(A));
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(A.rows(), -1.0, 2.0);
    EXPECT_LT((A * automatic.solve(b) - b).norm(), 1e-12 * b.norm());
  }
}

}  // namespace
}  // namespace ricci
