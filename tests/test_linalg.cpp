// SparseCholesky against known answers: residuals, agreement with Eigen's SimplicialLDLT, reuse of
// one analysis across values and automatic re-analysis across patterns, failure on indefinite
// matrices, and a grid of 102400 unknowns for CHOLMOD's supernodal path.
#include <gtest/gtest.h>

#include <tbb/global_control.h>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "blas_threads.hpp"
#include "huge_pages.hpp"
#include "ricci/error.hpp"
#include "ricci/flow/conformal_structure.hpp"
#include "ricci/flow/hessian_assembly.hpp"
#include "ricci/flow/metric_state.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/linalg/conjugate_gradients.hpp"
#include "ricci/linalg/sparse_cholesky.hpp"
#include "ricci/mesh/io.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

using Eigen::SparseMatrix;
using Eigen::VectorXd;
using Triplets = std::vector<Eigen::Triplet<double>>;

// 5-point Laplacian of a w x h grid (vertex x + w*y), plus shift * I.
SparseMatrix<double> grid_laplacian(int w, int h, double shift) {
  Triplets t;
  const auto id = [w](int x, int y) { return x + w * y; };
  const auto edge = [&t](int a, int b) {
    t.emplace_back(a, b, -1.0);
    t.emplace_back(b, a, -1.0);
    t.emplace_back(a, a, 1.0);
    t.emplace_back(b, b, 1.0);
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      t.emplace_back(id(x, y), id(x, y), shift);
      if (x + 1 < w) edge(id(x, y), id(x + 1, y));
      if (y + 1 < h) edge(id(x, y), id(x, y + 1));
    }
  SparseMatrix<double> A(w * h, w * h);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

// B^T B + I with B a random sparse m x n matrix.
SparseMatrix<double> random_spd(int m, int n, double density, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), coin(0.0, 1.0);
  Triplets t;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j)
      if (coin(rng) < density) t.emplace_back(i, j, u(rng));
  SparseMatrix<double> B(m, n), I(n, n);
  B.setFromTriplets(t.begin(), t.end());
  I.setIdentity();
  return SparseMatrix<double>(B.transpose() * B) + I;
}

VectorXd random_vector(Eigen::Index n, std::mt19937& rng) {
  std::normal_distribution<double> g;
  VectorXd v(n);
  for (double& x : v) x = g(rng);
  return v;
}

double residual(const SparseMatrix<double>& A, const VectorXd& x, const VectorXd& b) {
  return (A * x - b).norm() / b.norm();
}

// B(k, l) = A(p[k], p[l]), in full.
SparseMatrix<double> permuted(const SparseMatrix<double>& A, const std::vector<int>& p) {
  std::vector<int> pinv(p.size());
  for (std::size_t k = 0; k < p.size(); ++k)
    pinv[static_cast<std::size_t>(p[k])] = static_cast<int>(k);
  Triplets t;
  for (int j = 0; j < A.outerSize(); ++j)
    for (SparseMatrix<double>::InnerIterator it(A, j); it; ++it)
      t.emplace_back(pinv[static_cast<std::size_t>(it.row())], pinv[static_cast<std::size_t>(j)],
                     it.value());
  SparseMatrix<double> B(A.rows(), A.cols());
  B.setFromTriplets(t.begin(), t.end());
  return B;
}

// Factorizes A (expected SPD) and checks x = A^-1 b by its residual and against SimplicialLDLT.
void expect_solves(SparseCholesky& chol, const SparseMatrix<double>& A, std::mt19937& rng) {
  ASSERT_TRUE(chol.factorize(A));
  EXPECT_TRUE(chol.factorized());
  const VectorXd b = random_vector(A.rows(), rng);
  const VectorXd x = chol.solve(b);
  EXPECT_LT(residual(A, x, b), 1e-12);
  const Eigen::SimplicialLDLT<SparseMatrix<double>> ldlt(A);
  ASSERT_EQ(ldlt.info(), Eigen::Success);
  const VectorXd reference = ldlt.solve(b);
  EXPECT_LT((x - reference).norm() / reference.norm(), 1e-10);
}

TEST(SparseCholesky, Backend) {
  const std::string backend = SparseCholesky::backend();
  EXPECT_EQ(backend, RICCI_EXPECT_CHOLMOD ? "cholmod" : "eigen-simplicial");
}

TEST(SparseCholesky, SolvesGridLaplacianAndRandomSpd) {
  std::mt19937 rng(1);
  SparseCholesky chol;
  EXPECT_FALSE(chol.analyzed());
  chol.analyze(grid_laplacian(30, 20, 1e-3));
  EXPECT_TRUE(chol.analyzed());
  EXPECT_FALSE(chol.factorized());
  expect_solves(chol, grid_laplacian(30, 20, 1e-3), rng);

  SparseCholesky other;  // factorize() analyzes by itself
  expect_solves(other, random_spd(300, 200, 0.03, rng), rng);
}

// The front ends' re-execution adds huge pages, a fixed mmap threshold and a high trim threshold
// to GLIBC_TUNABLES, keeping what the user set.
TEST(HugePages, TunablesAddOursAndKeepTheUsers) {
  EXPECT_EQ(ricci::app::huge_page_tunables(""),
            "glibc.malloc.hugetlb=1:glibc.malloc.mmap_threshold=4194304:"
            "glibc.malloc.trim_threshold=268435456");
  EXPECT_EQ(ricci::app::huge_page_tunables("glibc.malloc.trim_threshold=0"),
            "glibc.malloc.trim_threshold=0:glibc.malloc.hugetlb=1:"
            "glibc.malloc.mmap_threshold=4194304");
  EXPECT_EQ(
      ricci::app::huge_page_tunables("glibc.malloc.mmap_threshold=1:glibc.malloc.trim_threshold=2"),
      "glibc.malloc.mmap_threshold=1:glibc.malloc.trim_threshold=2:glibc.malloc.hugetlb=1");
}

// The front ends' switch that first-touches CHOLMOD's large blocks from TBB threads: off by
// default, it reports its previous state, and a factorization whose factor is well above its
// 32 MB threshold (a 420 x 420 grid under nested dissection) solves to the same bits with it on.
TEST(SparseCholesky, PretouchingLargeBlocksChangesNoResult) {
  if (std::string(SparseCholesky::backend()) != "cholmod") GTEST_SKIP() << "Eigen backend";
  std::mt19937 rng(11);
  const SparseMatrix<double> A = grid_laplacian(420, 420, 1e-3);
  const VectorXd b = random_vector(A.rows(), rng);
  EXPECT_FALSE(SparseCholesky::pretouch_large_blocks(false));  // off unless a front end asks
  SparseCholesky plain;
  ASSERT_TRUE(plain.factorize(A));
  EXPECT_GT(plain.factor_nonzeros() * 8, 32e6);
  const VectorXd x_plain = plain.solve(b);
  EXPECT_FALSE(SparseCholesky::pretouch_large_blocks(true));
  SparseCholesky touched;
  ASSERT_TRUE(touched.factorize(A));
  const VectorXd x_touched = touched.solve(b);
  EXPECT_TRUE(SparseCholesky::pretouch_large_blocks(false));
  EXPECT_EQ(touched.factor_nonzeros(), plain.factor_nonzeros());
  ASSERT_EQ(x_touched.size(), x_plain.size());
  for (Eigen::Index i = 0; i < x_plain.size(); ++i) ASSERT_EQ(x_touched[i], x_plain[i]) << i;
  EXPECT_LT(residual(A, x_touched, b), 1e-12);
}

// What the front ends' re-execution adds: the tunables only in THP "madvise" mode, without the
// user's hugetlb tunable and before the first re-execution; one BLAS thread only where the front
// end wants it and the user chose no count; nothing (no re-execution) when neither applies.
TEST(HugePages, ReexecPlanAddsOnlyWhatIsMissing) {
  using ricci::app::reexec_plan;
  const std::string madvise = "always [madvise] never", always = "[always] madvise never";
  auto plan = [&](const std::string& mode, const std::string& tunables, bool set, bool chosen,
                  bool want) {
    const ricci::app::ReexecPlan p = reexec_plan(mode, tunables, set, chosen, want);
    return std::pair<bool, bool>(p.tunables, p.one_blas_thread);
  };
  EXPECT_EQ(plan(madvise, "", false, false, true), std::pair(true, true));
  EXPECT_EQ(plan(madvise, "", false, false, false), std::pair(true, false));  // the benchmarks
  EXPECT_EQ(plan(always, "", false, false, true), std::pair(false, true));
  EXPECT_EQ(plan(madvise, "glibc.malloc.hugetlb=0", false, false, true), std::pair(false, true));
  EXPECT_EQ(plan(madvise, "", true, false, true), std::pair(false, true));  // a bench's child
  EXPECT_EQ(plan(madvise, "", false, true, true), std::pair(true, false));  // the user's count
  EXPECT_EQ(plan(always, "", true, true, true), std::pair(false, false));
  EXPECT_EQ(plan("", "", false, false, false), std::pair(false, false));
}

// The front ends run CHOLMOD on one OpenBLAS thread (app/blas_threads.hpp): the count is set
// and read back, the supernodal factorization of a 200 x 200 grid solves alike on one thread and
// on OpenBLAS's default, and a count the user set in the environment stands.
TEST(BlasThreads, OneThreadSolvesAsTheDefault) {
  const int default_threads = ricci::app::blas_threads();
  if (default_threads == 0) GTEST_SKIP() << "the BLAS is not OpenBLAS: nothing to set";
  std::mt19937 rng(3);
  const SparseMatrix<double> A = grid_laplacian(200, 200, 1e-3);
  const VectorXd b = random_vector(A.rows(), rng);
  SparseCholesky chol;
  chol.analyze(A);
  ASSERT_TRUE(chol.factorize(A));
  const VectorXd x_default = chol.solve(b);
  ASSERT_TRUE(ricci::app::set_blas_threads(1));
  EXPECT_EQ(ricci::app::blas_threads(), 1);
  ASSERT_TRUE(chol.factorize(A));
  const VectorXd x_one = chol.solve(b);
  EXPECT_LT(residual(A, x_one, b), 1e-12);
  EXPECT_LT((x_one - x_default).norm() / x_default.norm(), 1e-12);
  ricci::app::set_blas_threads(default_threads);
  EXPECT_EQ(ricci::app::blas_threads(), default_threads);

  ::setenv("OPENBLAS_NUM_THREADS", "2", 1);
  EXPECT_FALSE(ricci::app::single_threaded_blas());
  EXPECT_EQ(ricci::app::blas_threads(), default_threads);
  ::unsetenv("OPENBLAS_NUM_THREADS");
  if (!std::getenv("GOTO_NUM_THREADS") && !std::getenv("OMP_NUM_THREADS")) {
    EXPECT_TRUE(ricci::app::single_threaded_blas());
    EXPECT_EQ(ricci::app::blas_threads(), 1);
  }
  ricci::app::set_blas_threads(default_threads);
}

// analyze_permuted: the returned p is a permutation, B = A(p, p) factorizes and solves in that
// order (x_B[k] = x[p[k]] for b_B[k] = b[p[k]]), on the supernodal path (a 200 x 200 grid under
// nested dissection) and the simplicial one (random SPD, AMD); a matrix of another pattern is
// analyzed anew and solved in its own order.
TEST(SparseCholesky, AnalyzePermutedFactorizesThePermutedMatrix) {
  std::mt19937 rng(7);
  for (const SparseMatrix<double>& A :
       {grid_laplacian(200, 200, 1e-3), random_spd(300, 200, 0.03, rng)}) {
    SparseCholesky chol;
    // The lower triangle, as the flow's assembler gives it (B's pattern is then the one the
    // analysis predicted and factorize() takes it in place); A full gives the same p.
    SparseMatrix<double> lower = A.triangularView<Eigen::Lower>();
    lower.makeCompressed();
    const std::vector<int> p = chol.analyze_permuted(lower);
    SparseCholesky full;
    EXPECT_EQ(full.analyze_permuted(A), p);
    ASSERT_EQ(p.size(), static_cast<std::size_t>(A.rows()));
    std::vector<char> seen(p.size(), 0);
    for (int k : p) {
      ASSERT_GE(k, 0);
      ASSERT_LT(k, A.rows());
      EXPECT_FALSE(seen[static_cast<std::size_t>(k)]);
      seen[static_cast<std::size_t>(k)] = 1;
    }
    const SparseMatrix<double> B_full = permuted(A, p);
    for (std::size_t k = 0; k < std::min<std::size_t>(p.size(), 5); ++k)
      EXPECT_EQ(B_full.coeff(static_cast<Eigen::Index>(k), 0), A.coeff(p[k], p[0]));
    SparseMatrix<double> B = B_full.triangularView<Eigen::Lower>();
    B.makeCompressed();
    ASSERT_TRUE(chol.factorize(B));
    const VectorXd b = random_vector(A.rows(), rng);
    VectorXd bB(b.size());
    for (std::size_t k = 0; k < p.size(); ++k) bB[static_cast<Eigen::Index>(k)] = b[p[k]];
    const VectorXd xB = chol.solve(bB);
    const Eigen::SimplicialLDLT<SparseMatrix<double>> ldlt(A);
    const VectorXd x = ldlt.solve(b);
    double worst = 0;
    for (std::size_t k = 0; k < p.size(); ++k)
      worst = std::max(worst, std::abs(xB[static_cast<Eigen::Index>(k)] - x[p[k]]));
    EXPECT_LT(worst, 1e-9 * x.lpNorm<Eigen::Infinity>());
    EXPECT_LT(residual(B_full, xB, bB), 1e-12);
    // Another pattern: analyzed anew, solved in its own order.
    expect_solves(chol, grid_laplacian(17, 13, 0.5), rng);
  }
}

// A matrix of the analyzed size and number of stored entries but another pattern (the analysis
// keeps only a hash of its pattern) is analyzed anew: one off-diagonal pair of a grid Laplacian
// moved elsewhere, kept diagonally dominant.
TEST(SparseCholesky, SameSizeAndCountOtherPatternIsAnalyzedAnew) {
  std::mt19937 rng(5);
  const SparseMatrix<double> A = grid_laplacian(30, 20, 1e-3);
  Triplets t;
  for (int j = 0; j < A.outerSize(); ++j)
    for (SparseMatrix<double>::InnerIterator it(A, j); it; ++it)
      if (!((it.row() == 0 && it.col() == 1) || (it.row() == 1 && it.col() == 0)))
        t.emplace_back(it.row(), it.col(), it.value());
  t.emplace_back(0, 40, -0.5);
  t.emplace_back(40, 0, -0.5);
  t.emplace_back(0, 0, 1.0);
  t.emplace_back(40, 40, 1.0);
  SparseMatrix<double> B(A.rows(), A.cols());
  B.setFromTriplets(t.begin(), t.end());
  B.makeCompressed();
  ASSERT_EQ(B.nonZeros(), A.nonZeros());
  SparseCholesky chol;
  expect_solves(chol, A, rng);
  expect_solves(chol, B, rng);
  expect_solves(chol, A, rng);
}

TEST(SparseCholesky, SolveIsRepeatable) {
  std::mt19937 rng(2);
  const SparseMatrix<double> A = grid_laplacian(12, 9, 0.1);
  SparseCholesky chol;
  ASSERT_TRUE(chol.factorize(A));
  for (int i = 0; i < 3; ++i) {
    const VectorXd b = random_vector(A.rows(), rng);
    EXPECT_LT(residual(A, chol.solve(b), b), 1e-12);
  }
}

TEST(SparseCholesky, ReadsOnlyTheLowerTriangleOfAnyStorage) {
  std::mt19937 rng(3);
  const SparseMatrix<double> A = grid_laplacian(15, 15, 1e-2);
  const VectorXd b = random_vector(A.rows(), rng);
  SparseCholesky full, lower, uncompressed;
  ASSERT_TRUE(full.factorize(A));
  ASSERT_TRUE(lower.factorize(SparseMatrix<double>(A.triangularView<Eigen::Lower>())));
  SparseMatrix<double> U = A;
  U.coeffRef(0, 1) = 1e6;  // an upper entry disagreeing with its mirror, which is the one read
  U.uncompress();
  ASSERT_FALSE(U.isCompressed());
  ASSERT_TRUE(uncompressed.factorize(U));
  const VectorXd x = full.solve(b);
  EXPECT_LT(residual(A, x, b), 1e-12);
  EXPECT_LT((lower.solve(b) - x).norm(), 1e-12 * x.norm());
  EXPECT_LT((uncompressed.solve(b) - x).norm(), 1e-12 * x.norm());
}

TEST(SparseCholesky, ReusesTheAnalysisAndReanalyzesANewPattern) {
  std::mt19937 rng(4);
  const SparseMatrix<double> L = grid_laplacian(25, 18, 0.0);
  SparseMatrix<double> I(L.rows(), L.cols());
  I.setIdentity();
  SparseMatrix<double> D = I;
  for (Eigen::Index i = 0; i < D.rows(); ++i) D.coeffRef(i, i) = 0.5 + static_cast<double>(i % 7);

  SparseCholesky chol;
  chol.analyze(L + 1e-3 * I);
  expect_solves(chol, 2.5 * L + 1e-2 * I, rng);
  expect_solves(chol, L + D, rng);
  expect_solves(chol, 0.1 * L + 3.0 * I, rng);

  expect_solves(chol, grid_laplacian(40, 31, 1e-3), rng);  // new size
  // Same size and nonzero count as 25 x 18, another pattern: must be detected too.
  expect_solves(chol, grid_laplacian(18, 25, 1e-3), rng);
}

TEST(SparseCholesky, IndefiniteMatrixFails) {
  std::mt19937 rng(5);
  SparseMatrix<double> D(2, 2);
  D.insert(0, 0) = 1.0;
  D.insert(1, 1) = -1.0;
  const SparseMatrix<double> shifted_down = grid_laplacian(60, 50, -0.5);  // eigenvalues < 0 too

  for (const SparseMatrix<double>& A : {D, shifted_down}) {
    SparseCholesky chol;
    EXPECT_FALSE(chol.factorize(A));
    EXPECT_TRUE(chol.analyzed());
    EXPECT_FALSE(chol.factorized());
    EXPECT_THROW(chol.solve(VectorXd::Ones(A.rows())), SolverError);
  }

  // A failure after a success discards the old factorization; the next success restores it.
  SparseCholesky chol;
  const SparseMatrix<double> good = grid_laplacian(60, 50, 0.5);
  ASSERT_TRUE(chol.factorize(good));
  EXPECT_FALSE(chol.factorize(shifted_down));
  EXPECT_THROW(chol.solve(VectorXd::Ones(good.rows())), SolverError);
  expect_solves(chol, good, rng);
}

TEST(SparseCholesky, RejectsMisuse) {
  SparseCholesky chol;
  EXPECT_THROW(chol.solve(VectorXd::Ones(4)), SolverError);
  const SparseMatrix<double> A = grid_laplacian(2, 2, 1.0);
  chol.analyze(A);
  EXPECT_THROW(chol.solve(VectorXd::Ones(4)), SolverError);
  ASSERT_TRUE(chol.factorize(A));
  EXPECT_THROW(chol.solve(VectorXd::Ones(5)), InvalidInput);
  EXPECT_THROW(chol.analyze(SparseMatrix<double>(3, 4)), InvalidInput);
  EXPECT_THROW(chol.factorize(SparseMatrix<double>(4, 3)), InvalidInput);
}

TEST(SparseCholesky, MovesKeepTheFactorization) {
  std::mt19937 rng(6);
  const SparseMatrix<double> A = grid_laplacian(10, 10, 0.1);
  const VectorXd b = random_vector(A.rows(), rng);
  SparseCholesky a;
  ASSERT_TRUE(a.factorize(A));
  SparseCholesky b2(std::move(a));
  EXPECT_LT(residual(A, b2.solve(b), b), 1e-12);
  SparseCholesky c;
  c = std::move(b2);
  EXPECT_LT(residual(A, c.solve(b), b), 1e-12);
  EXPECT_FALSE(b2.factorized());  // NOLINT(bugprone-use-after-move): moved-from is reusable
  EXPECT_THROW(b2.solve(b), SolverError);
  EXPECT_TRUE(b2.factorize(A));
  EXPECT_LT(residual(A, b2.solve(b), b), 1e-12);
}

// Factorizes A (or its lower triangle `lower`, where given) with the parallel solve and with
// CHOLMOD's own, expects the parallel one in use, and solves a random b with both: they agree to
// 1e-13, with a residual in A below 1e-12 and within 10 times CHOLMOD's. Returns b and the two
// solutions.
struct AgreeingSolves {
  VectorXd b, parallel, sequential;
};
AgreeingSolves expect_parallel_agrees(SparseCholesky& parallel, SparseCholesky& sequential,
                                      const SparseMatrix<double>& A, std::mt19937& rng,
                                      const SparseMatrix<double>* lower = nullptr) {
  sequential.set_parallel_solve(false);
  AgreeingSolves out;
  EXPECT_TRUE(parallel.factorize(lower ? *lower : A));
  EXPECT_TRUE(sequential.factorize(lower ? *lower : A));
  EXPECT_TRUE(parallel.parallel_solve());
  EXPECT_FALSE(sequential.parallel_solve());
  out.b = random_vector(A.rows(), rng);
  out.parallel = parallel.solve(out.b);
  out.sequential = sequential.solve(out.b);
  EXPECT_LT((out.parallel - out.sequential).norm() / out.sequential.norm(), 1e-13);
  EXPECT_LT(residual(A, out.parallel, out.b), 1e-12);
  EXPECT_LT(residual(A, out.parallel, out.b), 10 * residual(A, out.sequential, out.b) + 1e-15);
  return out;
}

// The parallel supernodal solves (src/linalg/supernodal_solve.hpp) of two grids side by side (two
// elimination trees; switched off and on again) and of a 400 x 400 grid, under the nested
// dissection and under AMD (an unbalanced elimination tree), agree with CHOLMOD's own sequential
// solve; on one TBB thread they give the same bits as on all; so after a refactorization with
// other values, and in the factorization's own order (analyze_permuted), where the solve runs in
// place; a small factor solves sequentially.
TEST(SparseCholesky, ParallelSupernodalSolveAgreesWithCholmods) {
  if (std::string(SparseCholesky::backend()) != "cholmod") GTEST_SKIP() << "CHOLMOD only";
  std::mt19937 rng(11);
  const SparseMatrix<double> A = grid_laplacian(400, 400, 1e-3);
  // Two grids side by side: an elimination forest of two trees.
  SparseMatrix<double> two(400 * 400 + 380 * 360, 400 * 400 + 380 * 360);
  {
    Triplets t;
    Eigen::Index offset = 0;
    for (const SparseMatrix<double>& g :
         {grid_laplacian(400, 400, 1e-3), grid_laplacian(380, 360, 1e-2)}) {
      for (int j = 0; j < g.outerSize(); ++j)
        for (SparseMatrix<double>::InnerIterator it(g, j); it; ++it)
          t.emplace_back(it.row() + offset, it.col() + offset, it.value());
      offset += g.rows();
    }
    two.setFromTriplets(t.begin(), t.end());
  }
  {
    SparseCholesky parallel, sequential;
    const AgreeingSolves s = expect_parallel_agrees(parallel, sequential, two, rng);
    // Switched off, at once; on again, from the next factorization.
    parallel.set_parallel_solve(false);
    EXPECT_FALSE(parallel.parallel_solve());
    EXPECT_EQ(parallel.solve(s.b), s.sequential);
    parallel.set_parallel_solve(true);
    ASSERT_TRUE(parallel.factorize(two));
    EXPECT_TRUE(parallel.parallel_solve());
    EXPECT_EQ(parallel.solve(s.b), s.parallel);
  }
  for (Ordering ordering : {Ordering::automatic, Ordering::amd}) {
    SCOPED_TRACE(ordering == Ordering::amd ? "AMD" : "automatic");
    SparseCholesky parallel(ordering), sequential(ordering);
    const AgreeingSolves s = expect_parallel_agrees(parallel, sequential, A, rng);
    VectorXd one_thread;
    {
      tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
      one_thread = parallel.solve(s.b);
    }
    for (Eigen::Index i = 0; i < s.parallel.size(); ++i)
      ASSERT_EQ(std::bit_cast<std::uint64_t>(one_thread[i]),
                std::bit_cast<std::uint64_t>(s.parallel[i]))
          << "row " << i;
    // Refactorized with other values (the schedule is the structure's): still agrees.
    expect_parallel_agrees(parallel, sequential, grid_laplacian(400, 400, 0.5), rng);
  }
  // In the factorization's own order (analyze_permuted, as the flows use it: solved in place).
  SparseCholesky parallel, sequential;
  const std::vector<int> p = parallel.analyze_permuted(A);
  ASSERT_EQ(sequential.analyze_permuted(A), p);
  const SparseMatrix<double> B = permuted(A, p);
  SparseMatrix<double> B_lower = B.triangularView<Eigen::Lower>();
  B_lower.makeCompressed();
  expect_parallel_agrees(parallel, sequential, B, rng, &B_lower);
  SparseCholesky small;
  ASSERT_TRUE(small.factorize(grid_laplacian(20, 20, 1e-3)));
  EXPECT_FALSE(small.parallel_solve());
}

// The factorization rounded to single precision (round_to_single): its solves are those of the
// rounded factor, close to the double ones but not equal, and the same on one thread as on all;
// as the preconditioner of conjugate gradients on a nearby matrix (a later Newton step's
// Hessian) they converge to the same tolerance in about as many iterations as the double factor;
// set_parallel_solve(false) leaves them as they are, the next factorization is double again,
// and a small (sequentially solved) factor is never rounded.
TEST(SparseCholesky, SinglePrecisionFactorPreconditions) {
  if (std::string(SparseCholesky::backend()) != "cholmod") GTEST_SKIP() << "CHOLMOD only";
  std::mt19937 rng(7);
  const SparseMatrix<double> A = grid_laplacian(400, 400, 1e-3);
  SparseCholesky chol, reference;
  reference.set_parallel_solve(false);
  ASSERT_TRUE(chol.factorize(A));
  ASSERT_TRUE(reference.factorize(A));
  ASSERT_TRUE(chol.parallel_solve());
  const VectorXd b = random_vector(A.rows(), rng);
  const VectorXd exact = reference.solve(b);
  EXPECT_FALSE(chol.single());
  const VectorXd x_double = chol.solve(b);
  ASSERT_TRUE(chol.round_to_single());
  EXPECT_TRUE(chol.single());
  EXPECT_TRUE(chol.round_to_single());  // already
  const VectorXd x_single = chol.solve(b);
  const double error = (x_single - exact).norm() / exact.norm();
  EXPECT_LT((x_double - exact).norm() / exact.norm(), 1e-13);
  EXPECT_GT(error, 1e-10);  // really rounded
  EXPECT_LT(error, 1e-6);   // measured 7.1e-8: float's 6e-8, hardly amplified
  VectorXd one_thread;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    one_thread = chol.solve(b);
  }
  for (Eigen::Index i = 0; i < b.size(); ++i)
    ASSERT_EQ(std::bit_cast<std::uint64_t>(one_thread[i]),
              std::bit_cast<std::uint64_t>(x_single[i]))
        << "row " << i;
  // Conjugate gradients on a nearby matrix, preconditioned by each factor.
  const SparseMatrix<double> near = grid_laplacian(400, 400, 3e-3);
  const SparseMatrix<double> near_full = near.selfadjointView<Eigen::Lower>();
  auto multiply = [&](const VectorXd& x, VectorXd& y) { y = near_full * x; };
  VectorXd with_single, with_double;
  const CgResult cg_single = preconditioned_cg(
      multiply, [&](const VectorXd& r) { return chol.solve(r); }, b, 1e-12, 100, with_single);
  const CgResult cg_double = preconditioned_cg(
      multiply, [&](const VectorXd& r) { return reference.solve(r); }, b, 1e-12, 100,
      with_double);
  ASSERT_TRUE(cg_single.converged);
  ASSERT_TRUE(cg_double.converged);
  EXPECT_LE(cg_single.iterations, cg_double.iterations + 1);
  EXPECT_LT((near_full * with_single - b).lpNorm<Eigen::Infinity>(), 2e-12);
  EXPECT_LT((with_single - with_double).norm() / with_double.norm(), 1e-9);
  // Switching the parallel solve off keeps the single values solvable, as they were.
  chol.set_parallel_solve(false);
  EXPECT_TRUE(chol.single());
  EXPECT_EQ(chol.solve(b), x_single);
  // Refactorized while off: double values, CHOLMOD's own solve (the reference's bits).
  ASSERT_TRUE(chol.factorize(A));
  EXPECT_FALSE(chol.single());
  EXPECT_FALSE(chol.parallel_solve());
  EXPECT_EQ(chol.solve(b), exact);
  chol.set_parallel_solve(true);
  // The next factorization writes double values again, solved in parallel.
  ASSERT_TRUE(chol.factorize(A));
  EXPECT_FALSE(chol.single());
  EXPECT_TRUE(chol.parallel_solve());
  EXPECT_LT((chol.solve(b) - exact).norm() / exact.norm(), 1e-13);
  SparseCholesky small;
  ASSERT_TRUE(small.factorize(grid_laplacian(20, 20, 1e-3)));
  EXPECT_FALSE(small.round_to_single());
  EXPECT_FALSE(small.single());
  SparseCholesky none;
  EXPECT_FALSE(none.round_to_single());
  // Values beyond float's range (a matrix scaled by 1e80: L about 1e40) or pivots below its
  // normal range (scaled by 1e-80: about 1e-40) leave no usable rounded factor: it is dropped,
  // and solving without a new factorization is an error, not infinities.
  for (double scale : {1e80, 1e-80}) {
    SCOPED_TRACE(scale);
    const SparseMatrix<double> S = scale * A;
    SparseCholesky scaled;
    ASSERT_TRUE(scaled.factorize(S));
    ASSERT_TRUE(scaled.parallel_solve());
    EXPECT_FALSE(scaled.round_to_single());
    EXPECT_FALSE(scaled.factorized());
    EXPECT_FALSE(scaled.single());
    EXPECT_THROW(scaled.solve(b), SolverError);
    ASSERT_TRUE(scaled.factorize(S));  // usable again, in double
    EXPECT_LT((scaled.solve(b) * scale - exact).norm() / exact.norm(), 1e-13);
  }
}

// On a real scan: the flow's Hessian (E2 vertex scaling at the input metric, vertex 0 held) of
// the 199k-face turbine blade from ../shared/meshes, in the factorization's own order as the flow
// assembles it, solves in parallel and agrees with CHOLMOD's solve.
TEST(SparseCholesky, ParallelSolveOfARealMeshHessian) {
  if (std::string(SparseCholesky::backend()) != "cholmod") GTEST_SKIP() << "CHOLMOD only";
  RICCI_REQUIRE_SHARED_MESHES(dir);
  const TriangleMesh t = read_mesh(dir / "turbineblade.ply").mesh;
  const SurfaceMesh mesh(t);
  const StructureInit init = make_conformal_structure(mesh, edge_lengths(mesh, t.positions),
                                                      Geometry::euclidean, Scheme::yamabe);
  const MetricState state = evaluate_metric(mesh, init.structure, init.u);
  ASSERT_TRUE(state.valid());
  std::vector<int> row_of(static_cast<std::size_t>(mesh.num_vertices()), -1);
  int n = 0;
  for (Vertex v : mesh.vertices())
    if (v.idx > 0 && !mesh.is_isolated(v)) row_of[static_cast<std::size_t>(v.idx)] = n++;
  SparseCholesky parallel, sequential;
  {
    HessianAssembler first(mesh, row_of, n);
    const std::vector<int> p = parallel.analyze_permuted(first.lower());
    ASSERT_EQ(sequential.analyze_permuted(first.lower()), p);
    std::vector<int> pinv(p.size());
    for (std::size_t k = 0; k < p.size(); ++k)
      pinv[static_cast<std::size_t>(p[k])] = static_cast<int>(k);
    for (int& r : row_of)
      if (r >= 0) r = pinv[static_cast<std::size_t>(r)];
  }
  HessianAssembler hessian(mesh, row_of, n);
  hessian.fill(mesh, state, Geometry::euclidean);
  const SparseMatrix<double> full = hessian.lower().selfadjointView<Eigen::Lower>();
  std::mt19937 rng(5);
  expect_parallel_agrees(parallel, sequential, full, rng, &hessian.lower());
}

TEST(SparseCholesky, LargeGrid) {
  std::mt19937 rng(7);
  const SparseMatrix<double> A = grid_laplacian(320, 320, 1e-3);  // 102400 unknowns
  SparseCholesky chol;
  chol.analyze(A);
  const auto start = std::chrono::steady_clock::now();
  ASSERT_TRUE(chol.factorize(A));
  const std::chrono::duration<double, std::milli> elapsed =
      std::chrono::steady_clock::now() - start;
  RecordProperty("factorize_ms", static_cast<int>(elapsed.count()));
  const VectorXd b = random_vector(A.rows(), rng);
  EXPECT_LT(residual(A, chol.solve(b), b), 1e-12);
}

}  // namespace
}  // namespace ricci
