#include "ricci/linalg/sparse_cholesky.hpp"

#include <fmt/format.h>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <exception>
#include <cstdint>
#include <cstdlib>
#include <utility>
#include <vector>

#include "ricci/error.hpp"
#include "ricci/linalg/nested_dissection.hpp"

#if RICCI_WITH_CHOLMOD
#include <cholmod.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <memory>

#include <tbb/task_arena.h>
#include <tbb/task_group.h>
#include "supernodal_solve.hpp"
#else
#include <Eigen/SparseCholesky>
#endif

namespace ricci {

using Eigen::SparseMatrix;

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
  // CHOLMOD's int interface reads the caller's matrix in place (Eigen's default index is int):
  // no copy of it is kept, nor of its pattern: a later matrix has the analyzed pattern when it
  // has its size, its number of stored entries and its 128-bit hash (pattern_hash; a copy was 10
  // MB for a 1M-face mesh's Hessian).
  // With stype -1 CHOLMOD reads the lower triangle and ignores entries above the diagonal.
  mutable cholmod_common common;  // cholmod_solve records its status here (see solve())
  cholmod_common side;            // for AMD's analysis, run beside the nested dissection's
  cholmod_factor* factor = nullptr;
  std::size_t n = 0, nnz = 0;           // the analyzed pattern's rows and stored entries
  std::array<std::uint64_t, 2> hash{};  // and its hash
  bool sorted = true;                   // its columns' row indices increase
  bool factorized = false;
  bool trimmed = false;  // the heap was trimmed since the analysis (factorize())
  Ordering used = Ordering::amd;
  int orderings_analyzed = 0;  // by the last analysis: 1 or 2 (automatic, both tried)
  bool raced = false;           // the last analysis ran AMD beside the dissection
  bool amd_kept_large = false;  // the last automatic analysis from kDissectionFirstRows kept AMD
  double lnz = 0, fl = 0;  // CHOLMOD's counts for the analysis kept
  // The solves of a large supernodal factor on TBB's threads (supernodal_solve.hpp): the
  // schedule of the analyzed structure, made at the first factorization after the analysis.
  bool parallel_allowed = true;
  std::unique_ptr<linalg_detail::SupernodalSolver> parallel;
  bool single = false;  // factor->x holds the values rounded to float (round_to_single())
  static constexpr double kParallelSolveEntries = 1 << 20;  // from 8 MB of factor values

  Impl() {
    cholmod_start(&common);
    common.print = 0;  // a library must not write to stdout
    common.error_handler = nullptr;
    common.supernodal = CHOLMOD_AUTO;
    // Supernodal only from 120 flops per factor entry on (CHOLMOD's default switch is 40). On
    // this project's meshes (2 cores, OpenBLAS) the simplicial factorization is 2.2 times as fast
    // at 70 flops per entry (face, camelhead: 17k unknowns), level at about 150 (horse,
    // camelhead subdivided), and the supernodal one 1.1 and 3 times as fast at 210 and 350 (a
    // 106k-face sphere, a 256k-face disk); simplicial solves are faster throughout.
    common.supernodal_switch = 120;
    // A simplicial LDL' (CHOLMOD's default for small problems) succeeds on indefinite matrices;
    // LL' fails on them, as factorize() promises.
    common.final_ll = true;
    // One method per analysis, AMD or the given nested dissection (see the header). CHOLMOD's
    // default also tries METIS on large meshes: on a 1M-face disk its factor is as small as the
    // nested dissection's, but its analysis takes 2.7 s against 0.3 to 0.5 s.
    common.nmethods = 1;
    cholmod_start(&side);
    side.print = 0;
    side.error_handler = nullptr;
    side.supernodal = common.supernodal;
    side.supernodal_switch = common.supernodal_switch;
    side.final_ll = common.final_ll;
    side.nmethods = 1;
  }
  ~Impl() {
    cholmod_free_factor(&factor, &common);
    cholmod_finish(&common);
    cholmod_finish(&side);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  bool analyzed() const { return factor != nullptr; }

  // Precondition: A is compressed.
  cholmod_sparse view(const SparseMatrix<double>& A) const {
    cholmod_sparse V{};
    V.nrow = V.ncol = static_cast<std::size_t>(A.rows());
    V.nzmax = static_cast<std::size_t>(A.nonZeros());
    // CHOLMOD takes non-const pointers but only reads a matrix it analyzes or factorizes.
    V.p = const_cast<int*>(A.outerIndexPtr());
    V.i = const_cast<int*>(A.innerIndexPtr());
    V.x = const_cast<double*>(A.valuePtr());
    V.stype = -1;
    V.itype = CHOLMOD_INT;
    V.xtype = CHOLMOD_REAL;
    V.dtype = CHOLMOD_DOUBLE;
    V.sorted = sorted;
    V.packed = true;
    return V;
  }

  std::size_t rows() const { return n; }

  // Two independent 64-bit multiply-xorshift hashes of the column pointers and row indices.
  static std::array<std::uint64_t, 2> pattern_hash(const int* outer, std::size_t cols,
                                                   const int* inner, std::size_t entries) {
    std::uint64_t a = 0x243f6a8885a308d3ULL, b = 0x13198a2e03707344ULL;
    auto mix = [&](std::uint32_t w) {
      a = (a ^ w) * 0x9e3779b97f4a7c15ULL;
      a ^= a >> 29;
      b = (b + w) * 0xc2b2ae3d27d4eb4fULL;
      b ^= b >> 31;
    };
    for (std::size_t j = 0; j <= cols; ++j) mix(static_cast<std::uint32_t>(outer[j]));
    for (std::size_t k = 0; k < entries; ++k) mix(static_cast<std::uint32_t>(inner[k]));
    return {a, b};
  }
  static std::array<std::uint64_t, 2> pattern_hash(const SparseMatrix<double>& A) {
    return pattern_hash(A.outerIndexPtr(), static_cast<std::size_t>(A.outerSize()),
                        A.innerIndexPtr(), static_cast<std::size_t>(A.nonZeros()));
  }

  // True when compressed A has the analyzed pattern (factorize() then reads it in place).
  bool takes(const SparseMatrix<double>& A) const {
    return A.rows() == A.cols() && static_cast<std::size_t>(A.outerSize()) == n &&
           static_cast<std::size_t>(A.nonZeros()) == nnz && pattern_hash(A) == hash;
  }

  [[noreturn]] void fail(const char* what) const {
    throw SolverError(fmt::format("SparseCholesky::{}: CHOLMOD failed ({}) on a {}x{} matrix", what,
                                  status_text(common.status), rows(), rows()));
  }

  cholmod_factor* analyze_amd(cholmod_sparse& A) {
    common.method[0].ordering = CHOLMOD_AMD;
    cholmod_factor* f = cholmod_analyze(&A, &common);
    if (!f) fail("analyze");
    return f;
  }

  // The analysis of the nested dissection's order (on `common`); null if CHOLMOD fails. Throws
  // what the dissection throws (a matrix too large for it, memory).
  cholmod_factor* analyze_dissection(const SparseMatrix<double>& A, cholmod_sparse& V) {
    std::vector<int> perm = nested_dissection_order(A);
    common.method[0].ordering = CHOLMOD_GIVEN;
    return cholmod_analyze_p(&V, perm.data(), nullptr, 0, &common);
  }

  // Of `factor` (with the counts lnz, fl and `used` already set for it, if any) and `amd` (with
  // its counts), keeps the one needing fewer flops, or the one there is; frees the other.
  void keep_cheaper(cholmod_factor*& amd, double amd_lnz, double amd_fl) {
    if (amd && (!factor || amd_fl < fl)) {
      std::swap(factor, amd);
      used = Ordering::amd;
      lnz = amd_lnz;
      fl = amd_fl;
    }
    cholmod_free_factor(&amd, &common);
  }

  // Precondition: A is compressed and square.
  void analyze(const SparseMatrix<double>& A, Ordering ordering) {
    parallel.reset();
    single = false;
    cholmod_free_factor(&factor, &common);
    trimmed = false;
    n = static_cast<std::size_t>(A.outerSize());
    nnz = static_cast<std::size_t>(A.nonZeros());
    hash = pattern_hash(A);
    const int* outer = A.outerIndexPtr();
    const int* inner = A.innerIndexPtr();
    sorted = true;
    for (std::size_t j = 0; j < n && sorted; ++j)
      for (int k = outer[j] + 1; k < outer[j + 1]; ++k)
        if (inner[k] <= inner[k - 1]) {
          sorted = false;
          break;
        }
    cholmod_sparse V = view(A);
    const bool small = A.rows() < SparseCholesky::kNestedDissectionMinRows;
    if (ordering == Ordering::amd || (ordering == Ordering::automatic && small)) {
      factor = analyze_amd(V);
      used = Ordering::amd;
      orderings_analyzed = 1;
      raced = false;
      lnz = common.lnz;
      fl = common.fl;
      return;
    }
    // Automatic from kDissectionFirstRows rows on: the dissection first, with every core, and AMD
    // only where the dissection's flops exceed kPlanarDissectionFlops n^1.5 (see the header).
    // After such an analysis kept AMD, the next one (a pattern after flips) races them instead.
    const bool large = A.rows() >= SparseCholesky::kDissectionFirstRows;
    if (ordering == Ordering::automatic && large && !amd_kept_large) {
      std::exception_ptr dissection_error;
      try {
        factor = analyze_dissection(A, V);
      } catch (...) {  // a matrix too large for the dissection, memory: AMD may still do
        dissection_error = std::current_exception();
      }
      orderings_analyzed = factor ? 1 : 0;
      raced = false;
      if (factor) {
        used = Ordering::nested_dissection;
        lnz = common.lnz;
        fl = common.fl;
        const double rows = static_cast<double>(A.rows());
        if (fl <= SparseCholesky::kPlanarDissectionFlops * rows * std::sqrt(rows)) return;
      }
      common.method[0].ordering = CHOLMOD_AMD;
      cholmod_factor* amd = cholmod_analyze(&V, &common);
      if (amd) ++orderings_analyzed;
      keep_cheaper(amd, common.lnz, common.fl);
      if (!factor && dissection_error) std::rethrow_exception(dissection_error);
      if (!factor) fail("analyze");
      amd_kept_large = used == Ordering::amd;
      return;
    }
    // Automatic: AMD's analysis runs in a task, on a cholmod_common of its own (`side`), while
    // the dissection's order (itself parallel, isolated so that this thread does not take up the
    // AMD task meanwhile) and analysis run here; the analysis needing fewer flops is kept, or the
    // one that succeeded. The factor kept may have been allocated through `side` and is then
    // refactorized and freed through `common`: both use SuiteSparse's one allocator, and only
    // the commons' memory statistics (which nothing here reads) are off.
    cholmod_factor* amd = nullptr;
    double amd_lnz = 0, amd_fl = 0;
    int amd_status = CHOLMOD_OK;
    {
      tbb::task_group tasks;
      if (ordering == Ordering::automatic)
        tasks.run([this, &A, &amd, &amd_lnz, &amd_fl, &amd_status] {
          cholmod_sparse B = view(A);
          side.method[0].ordering = CHOLMOD_AMD;
          amd = cholmod_analyze(&B, &side);
          amd_lnz = side.lnz;
          amd_fl = side.fl;
          amd_status = side.status;
        });
      try {
        factor = tbb::this_task_arena::isolate([&] { return analyze_dissection(A, V); });
      } catch (...) {
        // Automatic: AMD may still do (a matrix too large for the dissection, memory).
        tasks.wait();
        if (ordering != Ordering::automatic || !amd) {
          cholmod_free_factor(&amd, &common);
          throw;
        }  // and factor stays null
      }
      tasks.wait();
    }
    // AMD's common is needed again only by the next analysis: its workspace (about 12 bytes per
    // row) is not kept through the factorization.
    cholmod_free_work(&side);
    orderings_analyzed = (factor ? 1 : 0) + (amd ? 1 : 0);
    raced = ordering == Ordering::automatic;
    if (factor) {
      used = Ordering::nested_dissection;
      lnz = common.lnz;
      fl = common.fl;
    }
    keep_cheaper(amd, amd_lnz, amd_fl);
    if (!factor) {
      if (ordering == Ordering::automatic) common.status = amd_status;
      fail("analyze");
    }
    if (large && ordering == Ordering::automatic) amd_kept_large = used == Ordering::amd;
  }

  // The analysis of A, turned into one of B = A(p, p) in its own order (p: the analysis's
  // permutation, returned): the kept pattern becomes B's lower triangle and the factor's
  // permutation the identity, so that CHOLMOD factorizes B in place (its natural-ordering path)
  // and solves without permuting. The symbolic factor is already in the permuted numbering.
  std::vector<int> analyze_permuted(const SparseMatrix<double>& A, Ordering ordering) {
    analyze(A, ordering);
    const int* outer = A.outerIndexPtr();
    const int* inner = A.innerIndexPtr();
    const int* perm = static_cast<const int*>(factor->Perm);
    std::vector<int> p(perm, perm + n), pinv(n);
    for (std::size_t k = 0; k < n; ++k) pinv[static_cast<std::size_t>(p[k])] = static_cast<int>(k);
    // B's lower pattern: entry (i, j) of A's lower triangle (i >= j; CHOLMOD reads only that
    // triangle, and entries above it are skipped here too) is (pinv i, pinv j) of B, in the
    // column of the smaller index.
    std::vector<int> b_outer(n + 1, 0);
    for (std::size_t j = 0; j < n; ++j)
      for (int k = outer[j]; k < outer[j + 1]; ++k) {
        const int i = inner[static_cast<std::size_t>(k)];
        if (static_cast<std::size_t>(i) < j) continue;
        const int bi = pinv[static_cast<std::size_t>(i)], bj = pinv[j];
        ++b_outer[static_cast<std::size_t>(std::min(bi, bj)) + 1];
      }
    for (std::size_t j = 0; j < n; ++j) b_outer[j + 1] += b_outer[j];
    std::vector<int> b_inner(static_cast<std::size_t>(b_outer[n]));
    std::vector<int> next(b_outer.begin(), b_outer.end() - 1);
    for (std::size_t j = 0; j < n; ++j)
      for (int k = outer[j]; k < outer[j + 1]; ++k) {
        const int i = inner[static_cast<std::size_t>(k)];
        if (static_cast<std::size_t>(i) < j) continue;
        const int bi = pinv[static_cast<std::size_t>(i)], bj = pinv[j];
        b_inner[static_cast<std::size_t>(next[static_cast<std::size_t>(std::min(bi, bj))]++)] =
            std::max(bi, bj);
      }
    for (std::size_t j = 0; j < n; ++j)
      std::sort(b_inner.begin() + b_outer[j], b_inner.begin() + b_outer[j + 1]);
    nnz = b_inner.size();
    hash = pattern_hash(b_outer.data(), n, b_inner.data(), nnz);
    sorted = true;
    int* fp = static_cast<int*>(factor->Perm);
    for (std::size_t k = 0; k < n; ++k) fp[k] = static_cast<int>(k);
    if (factor->IPerm)
      for (std::size_t k = 0; k < n; ++k) static_cast<int*>(factor->IPerm)[k] = static_cast<int>(k);
    factor->ordering = CHOLMOD_NATURAL;
    return p;
  }

  static constexpr std::size_t kTrimRows = 1 << 16;

  // Precondition: A is compressed, with the analyzed pattern.
  bool factorize(const SparseMatrix<double>& A) {
    cholmod_sparse V = view(A);
#if defined(__GLIBC__)
    // The first factorization after a large analysis, which allocates the factor's values, is
    // where a flow peaks: what the heap holds freed but resident from the work before (the
    // mesh's construction, the analysis) goes back to the system first. On the 1M-face disk map
    // (glibc, transparent huge pages) peak RSS 612 -> 590 MB; a few milliseconds. Small
    // factorizations and refactorizations skip it (the pages would be faulted in again).
    if (n >= kTrimRows && !trimmed) malloc_trim(0);
    trimmed = true;
#endif
    single = false;  // CHOLMOD writes every value again, in double
    if (!parallel_allowed) parallel.reset();  // kept for single values only (set_parallel_solve)
    cholmod_factorize(&V, factor, &common);
    // The workspace (about 24 bytes per row) is not kept through the solves that follow: the
    // next analysis or factorization allocates it again.
    const int status = common.status;
    cholmod_free_work(&common);
    common.status = status;
    if (status < CHOLMOD_OK) fail("factorize");
    const bool ok = status != CHOLMOD_NOT_POSDEF && factor->minor == factor->n;
    if (ok && parallel_allowed && !parallel && factor->is_super && factor->is_ll &&
        static_cast<double>(factor->xsize) >= kParallelSolveEntries) {
      parallel = std::make_unique<linalg_detail::SupernodalSolver>(supernodal());
      if (!parallel->worthwhile()) parallel.reset();
    }
    return ok;
  }

  linalg_detail::SupernodalFactor supernodal() const {
    linalg_detail::SupernodalFactor L;
    L.n = static_cast<int>(factor->n);
    L.nsuper = static_cast<int>(factor->nsuper);
    L.super = static_cast<const int*>(factor->super);
    L.pi = static_cast<const int*>(factor->pi);
    L.px = static_cast<const int*>(factor->px);
    L.s_rows = static_cast<const int*>(factor->s);
    if (single)
      L.x_single = static_cast<const float*>(factor->x);
    else
      L.x = static_cast<const double*>(factor->x);
    return L;
  }

  // The values as floats in the first half of their own array. Float k takes bytes 4k..4k+3,
  // which double k/2 held: after the first m values are converted, the next m (read from bytes
  // 8m..16m) are written to bytes 4m..8m, whose doubles are converted already, so each round
  // doubles the part converted and runs in parallel, its reads and writes apart. The first block
  // is converted in order, in place: float k is written over bytes below 8k, whose doubles are
  // read already. memcpy: read as double, written as float, without type punning.
  bool round_to_single() {
    if (single) return true;
    if (!parallel) return false;
    char* bytes = static_cast<char*>(factor->x);
    const std::size_t n_values = factor->xsize;
    std::atomic<bool> finite{true};
    auto convert = [bytes, &finite](std::size_t begin, std::size_t end) {
      bool ok = true;
      for (std::size_t i = begin; i < end; ++i) {
        double d;
        std::memcpy(&d, bytes + i * sizeof(double), sizeof d);
        const float f = static_cast<float>(d);
        ok = ok && std::isfinite(f);
        std::memcpy(bytes + i * sizeof(float), &f, sizeof f);
      }
      if (!ok) finite = false;
    };
    constexpr std::size_t kFirst = 4096;
    const std::size_t first = std::min(kFirst, n_values);
    convert(0, first);
    for (std::size_t done = first; done < n_values;) {
      const std::size_t end = std::min(2 * done, n_values);
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(done, end, 1 << 16),
          [&](const tbb::blocked_range<std::size_t>& r) { convert(r.begin(), r.end()); });
      done = end;
    }
    single = true;
    // A value beyond float's range, or a pivot below its normal range, leaves no usable factor
    // (the doubles are gone): the factorization is dropped, and the next solve needs a new one.
    bool usable = finite;
    const linalg_detail::SupernodalFactor L = supernodal();
    for (int s = 0; s < L.nsuper && usable; ++s) {
      const std::size_t rows = static_cast<std::size_t>(L.pi[s + 1] - L.pi[s]);
      for (int j = 0; j < L.super[s + 1] - L.super[s] && usable; ++j)
        usable = std::isnormal(L.x_single[static_cast<std::size_t>(L.px[s]) +
                                          static_cast<std::size_t>(j) * (rows + 1)]);
    }
    if (!usable) {
      factorized = false;
      single = false;
      return false;
    }
    return true;
  }

  Eigen::VectorXd solve(const Eigen::VectorXd& b) const {
    if (parallel) {  // x = P^T L^-T L^-1 P b, (P b)[k] = b[Perm[k]]
      const int* perm = static_cast<const int*>(factor->Perm);
      if (!perm || factor->ordering == CHOLMOD_NATURAL) {  // analyze_permuted's: in place
        Eigen::VectorXd x = b;
        parallel->solve(supernodal(), x.data());
        return x;
      }
      Eigen::VectorXd y(b.size()), x(b.size());
      for (Eigen::Index k = 0; k < b.size(); ++k) y[k] = b[perm[k]];
      parallel->solve(supernodal(), y.data());
      for (Eigen::Index k = 0; k < b.size(); ++k) x[perm[k]] = y[k];
      return x;
    }
    cholmod_dense B{};
    B.nrow = B.nzmax = B.d = static_cast<std::size_t>(b.size());
    B.ncol = 1;
    B.x = const_cast<double*>(b.data());  // cholmod_solve only reads B
    B.xtype = CHOLMOD_REAL;
    B.dtype = CHOLMOD_DOUBLE;
    cholmod_dense* X = cholmod_solve(CHOLMOD_A, factor, &B, &common);
    if (!X) fail("solve");
    Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(static_cast<double*>(X->x), b.size());
    cholmod_free_dense(&X, &common);
    return x;
  }
};

const char* SparseCholesky::backend() {
  return "cholmod";
}

void SparseCholesky::set_parallel_solve(bool on) {
  if (!impl_) impl_ = std::make_unique<Impl>();  // moved from
  impl_->parallel_allowed = on;
  if (!on && !impl_->single) impl_->parallel.reset();  // single values: only it can solve
}
bool SparseCholesky::parallel_solve() const {
  return impl_ && impl_->parallel != nullptr;
}

namespace {

// malloc, touching each 4 KB page of a block of 32 MB or more from TBB threads, 2 MB a task.
void* pretouching_malloc(std::size_t n) {
  void* p = std::malloc(n);
  constexpr std::size_t kLarge = std::size_t(32) << 20, kPiece = std::size_t(2) << 20;
  if (p && n >= kLarge) {
    char* bytes = static_cast<char*>(p);
    tbb::parallel_for(std::size_t(0), (n + kPiece - 1) / kPiece, [bytes, n](std::size_t k) {
      const std::size_t end = std::min(n, (k + 1) * kPiece);
      for (std::size_t i = k * kPiece; i < end; i += 4096) bytes[i] = 0;
    });
  }
  return p;
}

}  // namespace

bool SparseCholesky::pretouch_large_blocks(bool on) {
  const bool was = SuiteSparse_config.malloc_func == pretouching_malloc;
  SuiteSparse_config.malloc_func = on ? pretouching_malloc : std::malloc;
  return was;
}

#else

namespace {

// Overwrites the values of L with those of the lower triangle of A. False if that triangle's
// pattern is not L's: the analysis is then stale, and factorizing with it would be undefined,
// even when the size and nonzero count agree.
bool copy_lower_values(const SparseMatrix<double>& A, SparseMatrix<double>& L) {
  if (A.rows() != L.rows() || A.cols() != L.cols()) return false;
  const int* p = L.outerIndexPtr();
  const int* r = L.innerIndexPtr();
  double* x = L.valuePtr();
  for (Eigen::Index j = 0; j < A.outerSize(); ++j) {
    int k = p[j];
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

struct SparseCholesky::Impl {
  using Lower = SparseMatrix<double>;

  Lower lower;  // the analyzed pattern, refreshed by takes()
  Eigen::SimplicialLLT<Lower, Eigen::Lower> llt;
  bool is_analyzed = false;
  bool factorized = false;
  Ordering used = Ordering::amd;
  int orderings_analyzed = 1;
  bool raced = false;
  double lnz = 0, fl = 0;
  bool single = false;  // never: SimplicialLLT's values stay double

  bool analyzed() const { return is_analyzed; }
  bool round_to_single() { return false; }
  std::size_t rows() const { return static_cast<std::size_t>(lower.rows()); }
  // True when A's lower triangle has the analyzed pattern; its values are then copied.
  bool takes(const SparseMatrix<double>& A) { return copy_lower_values(A, lower); }
  void analyze(const SparseMatrix<double>& A, Ordering) {  // always AMD
    lower = A.triangularView<Eigen::Lower>();
    lower.makeCompressed();
    llt.analyzePattern(lower);
    is_analyzed = true;
  }
  std::vector<int> analyze_permuted(const SparseMatrix<double>& A, Ordering ordering) {
    analyze(A, ordering);  // Eigen permutes inside: the caller's order stays
    std::vector<int> p(static_cast<std::size_t>(A.rows()));
    for (std::size_t k = 0; k < p.size(); ++k) p[k] = static_cast<int>(k);
    return p;
  }
  bool factorize(const SparseMatrix<double>&) {  // the values takes() copied
    llt.factorize(lower);
    return llt.info() == Eigen::Success;
  }
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const { return llt.solve(b); }
};

const char* SparseCholesky::backend() {
  return "eigen-simplicial";
}

bool SparseCholesky::pretouch_large_blocks(bool) {
  return false;
}

void SparseCholesky::set_parallel_solve(bool) {}
bool SparseCholesky::parallel_solve() const {
  return false;
}

#endif

SparseCholesky::SparseCholesky(Ordering ordering)
    : ordering_(ordering), impl_(std::make_unique<Impl>()) {}
SparseCholesky::~SparseCholesky() = default;
SparseCholesky::SparseCholesky(SparseCholesky&&) noexcept = default;
SparseCholesky& SparseCholesky::operator=(SparseCholesky&&) noexcept = default;

void SparseCholesky::analyze(const SparseMatrix<double>& A) {
  if (A.rows() != A.cols())
    throw InvalidInput(fmt::format("SparseCholesky::analyze: the matrix is {}x{}, not square",
                                   A.rows(), A.cols()));
  if (!A.isCompressed()) {
    SparseMatrix<double> compressed = A;
    compressed.makeCompressed();
    analyze(compressed);
    return;
  }
  if (!impl_) impl_ = std::make_unique<Impl>();  // moved from
  impl_->factorized = false;
  impl_->analyze(A, ordering_);
}

std::vector<int> SparseCholesky::analyze_permuted(const SparseMatrix<double>& A) {
  if (A.rows() != A.cols())
    throw InvalidInput(fmt::format(
        "SparseCholesky::analyze_permuted: the matrix is {}x{}, not square", A.rows(), A.cols()));
  if (!A.isCompressed()) {
    SparseMatrix<double> compressed = A;
    compressed.makeCompressed();
    return analyze_permuted(compressed);
  }
  if (!impl_) impl_ = std::make_unique<Impl>();  // moved from
  impl_->factorized = false;
  return impl_->analyze_permuted(A, ordering_);
}

bool SparseCholesky::factorize(const SparseMatrix<double>& A) {
  if (!A.isCompressed()) {
    SparseMatrix<double> compressed = A;
    compressed.makeCompressed();
    return factorize(compressed);
  }
  if (!analyzed() || !impl_->takes(A)) analyze(A);
  impl_->factorized = false;
  impl_->factorized = impl_->factorize(A);
  return impl_->factorized;
}

Eigen::VectorXd SparseCholesky::solve(const Eigen::VectorXd& b) const {
  if (!factorized())
    throw SolverError("SparseCholesky::solve: no successful factorization to solve with");
  if (static_cast<std::size_t>(b.size()) != impl_->rows())
    throw InvalidInput(
        fmt::format("SparseCholesky::solve: right-hand side of size {} for a {}x{} "
                    "matrix",
                    b.size(), impl_->rows(), impl_->rows()));
  return impl_->solve(b);
}

bool SparseCholesky::analyzed() const {
  return impl_ && impl_->analyzed();
}
bool SparseCholesky::factorized() const {
  return impl_ && impl_->factorized;
}
bool SparseCholesky::round_to_single() {
  return factorized() && impl_->round_to_single();
}
bool SparseCholesky::single() const {
  return factorized() && impl_->single;
}
Ordering SparseCholesky::ordering_used() const {
  return analyzed() ? impl_->used : Ordering::automatic;
}
int SparseCholesky::orderings_analyzed() const {
  return analyzed() ? impl_->orderings_analyzed : 0;
}
bool SparseCholesky::raced() const {
  return analyzed() && impl_->raced;
}
double SparseCholesky::factor_nonzeros() const {
  return analyzed() ? impl_->lnz : 0.0;
}
double SparseCholesky::factorization_flops() const {
  return analyzed() ? impl_->fl : 0.0;
}

}  // namespace ricci
