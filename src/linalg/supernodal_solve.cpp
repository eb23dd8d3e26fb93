#include "supernodal_solve.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <queue>
#include <utility>

namespace ricci::linalg_detail {
namespace {

constexpr int kSubtrees = 16;  // the most a subtree may hold: 1/kSubtrees of L's entries

// Supernode s's block, its values from `values` (L.x or L.x_single).
template <class Value>
struct Block {
  int k1, ncol, nrow;
  const int* rows;
  const Value* x;
};

template <class Value>
Block<Value> block(const SupernodalFactor& L, const Value* values, int s) {
  const int k1 = L.super[s];
  return {k1, L.super[s + 1] - k1, L.pi[s + 1] - L.pi[s], L.s_rows + L.pi[s], values + L.px[s]};
}

// Forward: solves s's diagonal block and passes sum_j L[r, k1+j] y[k1+j] for each row r below it
// to below(r, value) (t: scratch of at least nrow - ncol).
template <class Value, class Below>
void forward(const Block<Value>& b, double* y, double* t, Below&& below) {
  const int m = b.nrow - b.ncol;
  std::fill(t, t + m, 0.0);
  for (int j = 0; j < b.ncol; ++j) {
    const Value* col = b.x + static_cast<std::size_t>(j) * static_cast<std::size_t>(b.nrow);
    const double yj = y[b.k1 + j] / static_cast<double>(col[j]);
    y[b.k1 + j] = yj;
    for (int i = j + 1; i < b.ncol; ++i) y[b.k1 + i] -= static_cast<double>(col[i]) * yj;
    const Value* low = col + b.ncol;
    for (int i = 0; i < m; ++i) t[i] += static_cast<double>(low[i]) * yj;
  }
  for (int i = 0; i < m; ++i) below(b.rows[b.ncol + i], t[i]);
}

// Backward: x[k1+j] from the rows below (final) and the block's later columns (w: scratch of at
// least nrow).
template <class Value>
void backward(const Block<Value>& b, double* x, double* w) {
  for (int i = b.ncol; i < b.nrow; ++i) w[i] = x[b.rows[i]];
  for (int j = b.ncol - 1; j >= 0; --j) {
    const Value* col = b.x + static_cast<std::size_t>(j) * static_cast<std::size_t>(b.nrow);
    // Four partial sums (the loop is a reduction the compiler does not reorder by itself).
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    int i = j + 1;
    for (; i + 3 < b.nrow; i += 4) {
      s0 += static_cast<double>(col[i]) * w[i];
      s1 += static_cast<double>(col[i + 1]) * w[i + 1];
      s2 += static_cast<double>(col[i + 2]) * w[i + 2];
      s3 += static_cast<double>(col[i + 3]) * w[i + 3];
    }
    for (; i < b.nrow; ++i) s0 += static_cast<double>(col[i]) * w[i];
    const double v = (x[b.k1 + j] - ((s0 + s1) + (s2 + s3))) / static_cast<double>(col[j]);
    x[b.k1 + j] = v;
    w[j] = v;
  }
}

}  // namespace

SupernodalSolver::SupernodalSolver(const SupernodalFactor& L) : n_(L.n) {
  auto at = [](int i) { return static_cast<std::size_t>(i); };
  const int ns = L.nsuper;
  std::vector<int> col_super(at(L.n));
  for (int s = 0; s < ns; ++s)
    for (int k = L.super[s]; k < L.super[s + 1]; ++k) col_super[at(k)] = s;
  // Parents (a larger index: the first row below the block is a later column) and the entries
  // of L in each subtree, children before parents.
  std::vector<int> parent(at(ns), -1);
  std::vector<double> weight(at(ns), 0.0);
  double total = 0;
  for (int s = 0; s < ns; ++s) {
    const auto b = block(L, L.x, s);
    max_rows_ = std::max(max_rows_, b.nrow);
    const double own = static_cast<double>(b.nrow) * b.ncol;
    total += own;
    weight[at(s)] += own;
    if (b.nrow > b.ncol) {
      const int p = col_super[at(b.rows[b.ncol])];
      parent[at(s)] = p;
      weight[at(p)] += weight[at(s)];
    }
  }
  std::vector<int>().swap(col_super);
  // Children lists (compressed).
  std::vector<int> child_start(at(ns) + 1, 0), children;
  for (int s = 0; s < ns; ++s)
    if (parent[at(s)] >= 0) ++child_start[at(parent[at(s)]) + 1];
  for (int s = 0; s < ns; ++s) child_start[at(s) + 1] += child_start[at(s)];
  children.resize(at(child_start[at(ns)]));
  {
    std::vector<int> next(child_start.begin(), child_start.end() - 1);
    for (int s = 0; s < ns; ++s)
      if (parent[at(s)] >= 0) children[at(next[at(parent[at(s)])]++)] = s;
  }
  // Split the heaviest subtree (ties: the larger index) while it holds more than its share.
  using Item = std::pair<double, int>;
  std::priority_queue<Item> heap;
  for (int s = 0; s < ns; ++s)
    if (parent[at(s)] < 0) heap.emplace(weight[at(s)], s);
  // A single supernode heavier than the share stays a subtree of its own.
  std::vector<int> roots;
  while (!heap.empty()) {
    const auto [w, s] = heap.top();
    if (w <= total / kSubtrees) break;
    heap.pop();
    if (child_start[at(s)] == child_start[at(s) + 1]) {
      roots.push_back(s);
      continue;
    }
    top_.push_back(s);
    for (int c = child_start[at(s)]; c < child_start[at(s) + 1]; ++c)
      heap.emplace(weight[at(children[at(c)])], children[at(c)]);
  }
  while (!heap.empty()) {
    roots.push_back(heap.top().second);
    heap.pop();
  }
  std::sort(roots.begin(), roots.end());
  std::sort(top_.begin(), top_.end());
  // Each subtree's supernodes, ascending.
  for (int r : roots) {
    std::vector<int> nodes{r};
    for (std::size_t q = 0; q < nodes.size(); ++q)
      for (int c = child_start[at(nodes[q])]; c < child_start[at(nodes[q]) + 1]; ++c)
        nodes.push_back(children[at(c)]);
    std::sort(nodes.begin(), nodes.end());
    tasks_.push_back(std::move(nodes));
  }
  top_slot_.assign(at(L.n), -1);
  double top_weight = 0;
  for (int s : top_) {
    const auto b = block(L, L.x, s);
    top_weight += static_cast<double>(b.nrow) * b.ncol;
    for (int k = b.k1; k < b.k1 + b.ncol; ++k) {
      top_slot_[at(k)] = static_cast<int>(top_rows_.size());
      top_rows_.push_back(k);
    }
  }
  top_fraction_ = total > 0 ? top_weight / total : 0.0;
}

bool SupernodalSolver::worthwhile() const {
  return tasks_.size() >= 2 && top_fraction_ < 0.5 &&
         static_cast<double>(tasks_.size()) * static_cast<double>(top_rows_.size()) <= n_;
}

void SupernodalSolver::solve(const SupernodalFactor& L, double* y) const {
  if (L.x_single)
    solve_with(L, L.x_single, y);
  else
    solve_with(L, L.x, y);
}

template <class Value>
void SupernodalSolver::solve_with(const SupernodalFactor& L, const Value* values, double* y) const {
  const std::size_t ntop = top_rows_.size();
  const auto nt = tasks_.size();
  // Forward: the subtrees, their updates of top rows in buffers of their own.
  std::vector<double> buffers(nt * ntop, 0.0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nt, 1),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      std::vector<double> t(static_cast<std::size_t>(max_rows_));
                      for (std::size_t k = range.begin(); k != range.end(); ++k) {
                        double* buffer = buffers.data() + k * ntop;
                        for (int s : tasks_[k])
                          forward(block(L, values, s), y, t.data(), [&](int r, double v) {
                            const int slot = top_slot_[static_cast<std::size_t>(r)];
                            if (slot >= 0)
                              buffer[slot] += v;
                            else
                              y[r] -= v;
                          });
                      }
                    });
  for (std::size_t k = 0; k < nt; ++k)
    for (std::size_t i = 0; i < ntop; ++i) y[top_rows_[i]] -= buffers[k * ntop + i];
  std::vector<double>().swap(buffers);
  std::vector<double> t(static_cast<std::size_t>(max_rows_));
  for (int s : top_) forward(block(L, values, s), y, t.data(), [&](int r, double v) { y[r] -= v; });
  // Backward: the top part, then the subtrees.
  for (auto it = top_.rbegin(); it != top_.rend(); ++it) backward(block(L, values, *it), y, t.data());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nt, 1),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      std::vector<double> w(static_cast<std::size_t>(max_rows_));
                      for (std::size_t k = range.begin(); k != range.end(); ++k)
                        for (auto it = tasks_[k].rbegin(); it != tasks_[k].rend(); ++it)
                          backward(block(L, values, *it), y, w.data());
                    });
}

}  // namespace ricci::linalg_detail
