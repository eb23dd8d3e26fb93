// Sparse Cholesky factorization of symmetric positive definite matrices with the symbolic
// analysis (fill-reducing ordering, elimination tree, supernodes) separate from the numeric
// factorization, so that a sequence of matrices with one sparsity pattern - the Hessians of the
// Newton steps of a Ricci flow between edge flips - pays for the analysis once.
//
// Backend: CHOLMOD (supernodal, on the system BLAS, OpenBLAS when installed) when built with
// RICCI_WITH_CHOLMOD, else Eigen's SimplicialLLT; the choice is made in the .cpp (PIMPL) and the
// interface is the same. After BFF's and geometry-central's wrappers.
#pragma once

#include <Eigen/SparseCore>
#include <memory>

namespace ricci {

class SparseCholesky {
 public:
  SparseCholesky();
  ~SparseCholesky();
  SparseCholesky(SparseCholesky&&) noexcept;
  SparseCholesky& operator=(SparseCholesky&&) noexcept;

  // Symbolic analysis of the pattern of A (square, symmetric; only the lower triangle is read).
  // Throws InvalidInput if A is not square.
  void analyze(const Eigen::SparseMatrix<double>& A);
  // Numeric factorization of A, whose pattern must be the analyzed one (analyze() is called first
  // if it was not, or if the pattern's size or nonzero count changed). Returns false if A is not
  // positive definite (numerically); the factorization is then unusable until the next success.
  bool factorize(const Eigen::SparseMatrix<double>& A);
  // x = A^-1 b with the last successful factorization. Throws SolverError without one, and
  // InvalidInput if b has the wrong size.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;

  bool analyzed() const;
  bool factorized() const;
  static const char* backend();  // "cholmod-supernodal" or "eigen-simplicial"

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ricci
