// Internal: the triangular solves with a supernodal Cholesky factor L (A = L L^T, CHOLMOD's
// supernodal layout, read in place), on two or more threads.
//
// CHOLMOD's own solve walks the supernodes one after the other, on one thread. The solves are
// memory bound (each reads all of L twice: 430 MB of values for the 1.57M-face genus-2 surface's
// Hessian), and on this project's VM one thread streams 7.5 to 8 GB/s where two stream 14 to 16
// (the conjugate gradients of the flow and the polish apply L^-T L^-1 some 20 times a map).
// Measured on a 1000 x 1000 grid Laplacian (nested dissection, 3.4e7 entries in L): CHOLMOD's
// solve 0.093 s, this one 0.064 s on one thread and 0.036 s on two. Here the
// elimination tree of the supernodes (parent(s): the supernode holding the first row below s's
// diagonal block) is split into independent subtrees and a top part:
//
//   starting from the roots, the heaviest subtree (by the entries of L in it) is split - its
//   root moves to the top part, its children become subtrees - until every subtree holds at most
//   1/16 of L or is one supernode. With a nested-dissection order the top part is the
//   separators of the first few levels (14% to 20% of L on grids of 160k and 1M rows).
//
// Forward, L y = b: the subtrees in parallel, each in ascending order (children before parents),
// then the top part. A supernode s with columns k1..k2-1 and rows R (its own columns first) does
//     y[k1+j] /= L[k1+j, k1+j],  y[k1+i] -= L[k1+i, k1+j] y[k1+j] (i > j, within the block),
//     y[r] -= sum_j L[r, k1+j] y[k1+j]  for the rows r of R below the block,
// and the rows below lie in its ancestors: in its own subtree or in the top part. A subtree's
// updates of top rows go to a buffer of its own, added to y in subtree order once all are done,
// so the result does not depend on the number of threads or their timing. It agrees with
// CHOLMOD's solve to rounding: the sums are formed in other orders (here four partial sums in
// the backward dot products and buffered separator updates; there OpenBLAS's dtrsv and dgemv).
// Backward, L^T x = y: the top part in descending order, then the subtrees in parallel, each in
// descending order; a supernode reads only rows below it (its ancestors), which are final:
//     x[k1+j] = (x[k1+j] - sum_{i > j} L[row i, k1+j] x[row i]) / L[k1+j, k1+j],  j descending.
#pragma once

#include <cstddef>
#include <vector>

namespace ricci::linalg_detail {

// A supernodal factor's arrays (CHOLMOD's int version): supernode s holds columns
// super[s] .. super[s+1]-1, its row indices are s_rows[pi[s] .. pi[s+1]-1] (its own columns
// first, then the rows below in increasing order) and its values the column-major block
// x[px[s] ...] of (pi[s+1] - pi[s]) rows.
struct SupernodalFactor {
  int n = 0, nsuper = 0;
  const int* super = nullptr;
  const int* pi = nullptr;
  const int* px = nullptr;
  const int* s_rows = nullptr;
  const double* x = nullptr;
  const float* x_single = nullptr;  // instead of x: the values rounded to float, at the same offsets
};

class SupernodalSolver {
 public:
  // The schedule of L's structure: O(n + nsuper log nsuper) time, about 4 bytes per row and 4 per
  // supernode kept.
  explicit SupernodalSolver(const SupernodalFactor& L);

  // y := L^-T L^-1 y, in place (y has L.n entries). L: the structure the schedule was made for,
  // with its values (x, or x_single where that is set: read as float, computed in double).
  void solve(const SupernodalFactor& L, double* y) const;

  // Whether the schedule is worth running: at least two subtrees, the top part (solved on one
  // thread) below half of L, and the subtrees' buffers for the top rows below 8 bytes per row.
  bool worthwhile() const;

 private:
  template <class Value>
  void solve_with(const SupernodalFactor& L, const Value* values, double* y) const;

  std::vector<std::vector<int>> tasks_;  // each subtree's supernodes, ascending
  std::vector<int> top_;                 // the top part's supernodes, ascending
  std::vector<int> top_slot_;            // per row: its index among the top part's rows, or -1
  std::vector<int> top_rows_;            // the top part's rows (columns of its supernodes)
  int n_ = 0;
  int max_rows_ = 0;         // the most rows of a supernode
  double top_fraction_ = 0;  // of L's entries, solved on one thread
};

}  // namespace ricci::linalg_detail
