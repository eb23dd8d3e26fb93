// Sparse Cholesky factorization of symmetric positive definite matrices with the symbolic
// analysis (fill-reducing ordering, elimination tree, supernodes) separate from the numeric
// factorization, so that a sequence of matrices with one sparsity pattern - the Hessians of the
// Newton steps of a Ricci flow between edge flips - pays for the analysis once.
//
// Backend: CHOLMOD (supernodal on the system BLAS, OpenBLAS when installed, from 120 flops per
// factor entry on; simplicial below) when built with
// RICCI_WITH_CHOLMOD, else Eigen's SimplicialLLT; the choice is made in the .cpp (PIMPL) and the
// interface is the same. After BFF's and geometry-central's wrappers. CHOLMOD (its int
// interface) reads the caller's compressed matrix in place and keeps, of its pattern, only the
// size, the number of stored entries and a 128-bit hash (a copy of the pattern was 10 MB for a
// 1M-face mesh's Hessian), so that nothing but the factor is stored beside the caller's matrix.
// A later matrix with all three equal is taken to have the analyzed pattern: two patterns of one
// size and count that collide in 128 bits are the (about 2^-128) case this trades for memory.
//
// The fill-reducing ordering (CHOLMOD backend). `amd` and `nested_dissection` (on breadth-first
// level structures, linalg/nested_dissection.hpp) force one; the Eigen backend always uses AMD.
// `automatic`:
//  - below kNestedDissectionMinRows rows, AMD;
//  - below kDissectionFirstRows rows, both, AMD in a TBB task beside the dissection (raced()),
//    keeping the analysis whose numeric factorization needs fewer flops. On regular meshes
//    (subdivisions, as in bench_flow) the dissection wins from some 10^4 unknowns on (1M-face
//    disk: 36% fewer nonzeros in L and 3.2 times fewer flops); on scans and CAD meshes (horse,
//    stanford-bunny, turbineblade) AMD does, for 0.02 to 0.3 s more analysis than AMD alone;
//  - from kDissectionFirstRows rows on, the dissection first, on all the cores, and AMD only if
//    the dissection's factorization needs more than kPlanarDissectionFlops n^1.5 flops (n rows;
//    nested dissection of a planar graph needs O(n^1.5), Lipton, Rose and Tarjan 1979); the one
//    with fewer flops is kept. Racing AMD there cost more than it could gain: AMD takes a core
//    from the dissection, itself parallel, and at 0.35 to 0.9 s for 0.5M to 0.85M rows it often
//    finished last. In `ricci map` (2-core VM) the analysis of a 1M-face disk went 0.46-0.52 ->
//    0.34-0.35 s, of a 1.69M-face sphere 0.96 -> 0.61 s, of a 1.57M-face double torus 0.85 ->
//    0.57 s. CHOLMOD's flop counts as c = flops / n^1.5, dissection (AMD): the subdivided 1M-face
//    disk 27 (91) and 1.69M-face sphere 43 (79); scans subdivided, horse once 37 (31), twice 39
//    (44), stanford-bunny twice 51 (60), amo 48 (52), where the dissection is kept at no more
//    than 1.2 times AMD's flops; the CAD mesh turbineblade 67 (14), subdivided once 83 (27), where
//    AMD needs 3 to 5 times fewer flops and is tried and kept. There the dissection first costs
//    its own time, 0.2 to 0.3 s on turbineblade subdivided (a sphere map of 8 s), so after an
//    analysis of this size kept AMD, the next one (the pattern after flips) races the two.
#pragma once

#include <Eigen/SparseCore>
#include <memory>
#include <vector>

namespace ricci {

enum class Ordering { automatic, amd, nested_dissection };

class SparseCholesky {
 public:
  static constexpr long kNestedDissectionMinRows = 4096;
  static constexpr long kDissectionFirstRows = 65536;
  static constexpr double kPlanarDissectionFlops = 60;

  explicit SparseCholesky(Ordering ordering = Ordering::automatic);
  ~SparseCholesky();
  SparseCholesky(SparseCholesky&&) noexcept;
  SparseCholesky& operator=(SparseCholesky&&) noexcept;

  // Symbolic analysis of the pattern of A (square, symmetric; only the lower triangle is read).
  // Throws InvalidInput if A is not square.
  void analyze(const Eigen::SparseMatrix<double>& A);
  // Analyzes A and returns the fill-reducing permutation p the analysis chose (p[k]: the row of A
  // that is row k of the factor). From then on the factorization works in that order: factorize()
  // takes B = A(p, p) (its lower triangle, whose pattern the analysis predicted) and solve()
  // right-hand sides permuted alike. A caller that assembles B directly, with its rows numbered
  // in this order, saves CHOLMOD's permuted copy of the matrix (about 32 bytes per face of a mesh
  // Hessian) and two transposes per factorization on the supernodal path (the simplicial one
  // still makes one unpermuted transpose). A matrix of another pattern is analyzed anew, as by
  // factorize(). The Eigen backend returns the identity.
  std::vector<int> analyze_permuted(const Eigen::SparseMatrix<double>& A);
  // Numeric factorization of A, whose pattern must be the analyzed one (analyze() is called first
  // if it was not, or if A's pattern differs from the analyzed one). Returns false if A is not
  // positive definite (numerically); the factorization is then unusable until the next success.
  // With glibc, the first factorization after an analysis of at least 65536 rows first returns
  // the heap's free pages to the system (malloc_trim): the factor's allocation is where a flow
  // peaks. That touches only the process's allocator, never a result.
  bool factorize(const Eigen::SparseMatrix<double>& A);
  // x = A^-1 b with the last successful factorization. Throws SolverError without one, and
  // InvalidInput if b has the wrong size.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  // The solves of a large supernodal factor (from 2^20 entries, CHOLMOD) run on TBB's threads,
  // independent subtrees of its elimination tree side by side (src/linalg/supernodal_solve.hpp):
  // the same result for any number of threads, equal to CHOLMOD's sequential solve up to
  // rounding (its sums are formed in other orders). On by default; off, CHOLMOD's own solve (for
  // comparison). Switching it off takes effect at once (except for a factor rounded to single
  // precision, which only the parallel solve reads: then at the next factorization), on from the
  // next factorization.
  // parallel_solve(): the current
  // factorization's solves run so (false with the Eigen backend, a small or simplicial factor, or
  // an elimination tree without two subtrees worth running apart).
  void set_parallel_solve(bool on);
  bool parallel_solve() const;

  bool analyzed() const;
  bool factorized() const;
  // Rounds the factorization's values to single precision, in place, where the solves run on TBB's
  // threads (parallel_solve()): until the next factorization, solve() applies (L~ L~^T)^-1 for
  // the rounded factor L~ (read as float, computed in double), and reads half the memory each
  // time. The solves are memory bound (see parallel_solve), so each takes about half as long. For
  // preconditioning the conjugate gradients of a flow: L~ L~^T = A + E with |E| about 6e-8
  // |L| |L^T|, far closer to A than the earlier Newton step's Hessian the factorization is of;
  // not a direct solver for an ill-conditioned A. Returns whether the values are single now
  // (false without a factorization, with the Eigen backend or where the solves are not parallel).
  // The values stay single after set_parallel_solve(false): only the parallel solve reads them.
  // A value beyond float's range, or a pivot below its normal range, leaves no usable factor: the
  // factorization is then dropped (factorized() false, returns false) until the next one.
  bool round_to_single();
  bool single() const;
  // After analyze(): the ordering the analysis took (Ordering::amd or nested_dissection) and the
  // number of nonzeros of the Cholesky factor it predicts (0 with the Eigen backend).
  Ordering ordering_used() const;  // Ordering::automatic before any analysis
  int orderings_analyzed() const;  // by the last analysis: 1, or 2 when `automatic` tried both
  bool raced() const;  // the last analysis ran AMD beside the dissection (`automatic`, see above)
  double factor_nonzeros() const;
  double factorization_flops() const;  // CHOLMOD's count for the numeric factorization (0: Eigen)
  static const char* backend();        // "cholmod" or "eigen-simplicial"

  // A process-wide switch for the front ends (off by default; the library never turns it on):
  // CHOLMOD's blocks of 32 MB and more, the factor's values above all, are first touched by TBB
  // threads as they are allocated, in 2 MB pieces, instead of by the one thread that factorizes.
  // On the project's VM fresh pages fault in at 0.6 to 0.8 GB/s per thread, so the factorization
  // waited about 0.4 s for the 300 MB factor of a 1M-face disk on one thread: with the switch on,
  // its factorization phase 2.29-2.75 s -> 1.84-2.45 s (7 alternating pairs, each faster). It sets
  // SuiteSparse's malloc (SuiteSparse_config, global to the process) and returns whether it was
  // on; no effect with the Eigen backend. The memory and the results are the same.
  static bool pretouch_large_blocks(bool on);

 private:
  Ordering ordering_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ricci
