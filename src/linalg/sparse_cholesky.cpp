#include "ricci/linalg/sparse_cholesky.hpp"

#include <fmt/format.h>

#include "ricci/error.hpp"

#if RICCI_WITH_CHOLMOD
#include <cholmod.h>
#else
#include <Eigen/SparseCholesky>
#endif

namespace ricci {
namespace {

using Eigen::SparseMatrix;

// Overwrites the values of L with those of the lower triangle of A. False if that triangle's
// pattern is not L's: the analysis is then stale, and factorizing with it would be wrong (CHOLMOD)
// or undefined (Eigen), even when the size and nonzero count agree.
template <class I>
bool copy_lower_values(const SparseMatrix<double>& A, SparseMatrix<double, Eigen::ColMajor, I>& L) {
  if (A.rows() != L.rows() || A.cols() != L.cols()) return false;
  const I* p = L.outerIndexPtr();
  const I* r = L.innerIndexPtr();
  double* x = L.valuePtr();
  for (Eigen::Index j = 0; j < A.outerSize(); ++j) {
    I k = p[j];
    for (SparseMatrix<double>::InnerIterator it(A, j); it; ++it) {
      if (it.row() < j) continue;
      if (k == p[j + 1] || r[k] != it.row()) return false;
      x[k++] = it.value();
    }
    if (k != p[j + 1]) return false;
  }
  return true;
}

}  // namespace

#if RICCI_WITH_CHOLMOD

namespace {

const char* status_text(int status) {
  switch (status) {
    case CHOLMOD_NOT_INSTALLED:
      return "method not installed";
    case CHOLMOD_OUT_OF_MEMORY:
      return "out of memory";
    case CHOLMOD_TOO_LARGE:
      return "integer overflow";
    case CHOLMOD_INVALID:
      return "invalid input";
    case CHOLMOD_GPU_PROBLEM:
      return "GPU error";
    default:
      return "unknown error";
  }
}

}  // namespace

struct SparseCholesky::Impl {
  using Lower = SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>;

  // cholmod_l_solve records its status here, so solve() stays const only by making this mutable;
  // one object must not be solved with from two threads at once.
  mutable cholmod_common common;
  cholmod_factor* factor = nullptr;
  Lower lower;  // the lower triangle CHOLMOD reads in place; factorize() refreshes its values
  bool factorized = false;

  Impl() {
    cholmod_l_start(&common);
    common.print = 0;  // a library must not write to stdout
    common.error_handler = nullptr;
    common.supernodal = CHOLMOD_AUTO;
    // A simplicial LDL' (CHOLMOD's default for small problems) succeeds on indefinite matrices;
    // LL' fails on them, as factorize() promises.
    common.final_ll = true;
    // AMD only. CHOLMOD's default also tries METIS on large meshes and keeps the better
    // ordering: on a 1M-face disk METIS's numeric factorization is about 20% faster (1.8 s
    // against 2.3 s here), but its analysis takes 2.9 s against AMD's 0.9 s, and a flow makes
    // one or two factorizations per analysis (bench_flow).
    common.nmethods = 1;
    common.method[0].ordering = CHOLMOD_AMD;
  }
  ~Impl() {
    cholmod_l_free_factor(&factor, &common);
    cholmod_l_finish(&common);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  bool analyzed() const { return factor != nullptr; }

  cholmod_sparse view() {
    cholmod_sparse A{};
    A.nrow = A.ncol = lower.rows();
    A.nzmax = lower.nonZeros();
    A.p = lower.outerIndexPtr();
    A.i = lower.innerIndexPtr();
    A.x = lower.valuePtr();
    A.stype = -1;
    A.itype = CHOLMOD_LONG;
    A.xtype = CHOLMOD_REAL;
    A.dtype = CHOLMOD_DOUBLE;
    A.sorted = true;
    A.packed = true;
    return A;
  }

  [[noreturn]] void fail(const char* what) const {
    throw SolverError(fmt::format("SparseCholesky::{}: CHOLMOD failed ({}) on a {}x{} matrix", what,
                                  status_text(common.status), lower.rows(), lower.cols()));
  }

  void analyze() {
    cholmod_l_free_factor(&factor, &common);
    cholmod_sparse A = view();
    factor = cholmod_l_analyze(&A, &common);
    if (!factor) fail("analyze");
  }

  bool factorize() {
    cholmod_sparse A = view();
    cholmod_l_factorize(&A, factor, &common);
    if (common.status < CHOLMOD_OK) fail("factorize");
    return common.status != CHOLMOD_NOT_POSDEF && factor->minor == factor->n;
  }

  Eigen::VectorXd solve(const Eigen::VectorXd& b) const {
    cholmod_dense B{};
    B.nrow = B.nzmax = B.d = b.size();
    B.ncol = 1;
    B.x = const_cast<double*>(b.data());  // cholmod_l_solve only reads B
    B.xtype = CHOLMOD_REAL;
    B.dtype = CHOLMOD_DOUBLE;
    cholmod_dense* X = cholmod_l_solve(CHOLMOD_A, factor, &B, &common);
    if (!X) fail("solve");
    Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(static_cast<double*>(X->x), b.size());
    cholmod_l_free_dense(&X, &common);
    return x;
  }
};

const char* SparseCholesky::backend() {
  return "cholmod-supernodal";
}

#else

struct SparseCholesky::Impl {
  using Lower = SparseMatrix<double>;

  Lower lower;  // the analyzed pattern, refreshed by factorize()
  Eigen::SimplicialLLT<Lower, Eigen::Lower> llt;
  bool is_analyzed = false;
  bool factorized = false;

  bool analyzed() const { return is_analyzed; }
  void analyze() {
    llt.analyzePattern(lower);
    is_analyzed = true;
  }
  bool factorize() {
    llt.factorize(lower);
    return llt.info() == Eigen::Success;
  }
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const { return llt.solve(b); }
};

const char* SparseCholesky::backend() {
  return "eigen-simplicial";
}

#endif

SparseCholesky::SparseCholesky() : impl_(std::make_unique<Impl>()) {}
SparseCholesky::~SparseCholesky() = default;
SparseCholesky::SparseCholesky(SparseCholesky&&) noexcept = default;
SparseCholesky& SparseCholesky::operator=(SparseCholesky&&) noexcept = default;

void SparseCholesky::analyze(const SparseMatrix<double>& A) {
  if (A.rows() != A.cols())
    throw InvalidInput(fmt::format("SparseCholesky::analyze: the matrix is {}x{}, not square",
                                   A.rows(), A.cols()));
  if (!impl_) impl_ = std::make_unique<Impl>();  // moved from
  impl_->factorized = false;
  impl_->lower = A.triangularView<Eigen::Lower>();
  impl_->lower.makeCompressed();
  impl_->analyze();
}

bool SparseCholesky::factorize(const SparseMatrix<double>& A) {
  if (!analyzed() || !copy_lower_values(A, impl_->lower)) analyze(A);
  impl_->factorized = false;
  impl_->factorized = impl_->factorize();
  return impl_->factorized;
}

Eigen::VectorXd SparseCholesky::solve(const Eigen::VectorXd& b) const {
  if (!factorized())
    throw SolverError("SparseCholesky::solve: no successful factorization to solve with");
  if (b.size() != impl_->lower.rows())
    throw InvalidInput(
        fmt::format("SparseCholesky::solve: right-hand side of size {} for a {}x{} "
                    "matrix",
                    b.size(), impl_->lower.rows(), impl_->lower.rows()));
  return impl_->solve(b);
}

bool SparseCholesky::analyzed() const {
  return impl_ && impl_->analyzed();
}
bool SparseCholesky::factorized() const {
  return impl_ && impl_->factorized;
}

}  // namespace ricci
