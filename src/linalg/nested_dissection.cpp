#include "ricci/linalg/nested_dissection.hpp"

#include <fmt/format.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <utility>

#include "ricci/error.hpp"

namespace ricci {
namespace {

constexpr int kParallelSize = 1 << 14;  // parts at least this large are dissected as TBB tasks
constexpr int kDense = -2;              // the label of the dense vertices, ordered last
constexpr int kSeparator = -1;          // the label of vertices already ordered in a separator
// Labels are ints and up to 3 per vertex are handed out: a bound that keeps them from wrapping.
constexpr std::size_t kMaxVertices = INT32_MAX / 4;

// Every vertex carries the label of the part it is in; a part is dissected by one task, which
// alone writes the levels and labels of its vertices, but reads the labels of their neighbours,
// which another task may be rewriting: those accesses are atomic (relaxed: only equality with
// the reader's own label, which no other task writes, is asked).
class Dissector {
 public:
  Dissector(const std::vector<int>& xadj, const std::vector<int>& adjncy,
            const NestedDissectionOptions& options, std::vector<int>& order)
      : xadj_(xadj),
        adj_(adjncy),
        opt_(options),
        order_(order),
        label_(order.size(), 0),
        level_(order.size(), -1) {}

  void run() {
    const int n = static_cast<int>(order_.size());
    const double dense_degree = std::max(64.0, 10.0 * std::sqrt(static_cast<double>(n)));
    std::vector<int> ids, dense;
    ids.reserve(n);
    for (int v = 0; v < n; ++v) {
      if (xadj_[v + 1] - xadj_[v] > dense_degree) {
        dense.push_back(v);
        label_[v] = kDense;
      } else {
        ids.push_back(v);
      }
    }
    std::copy(dense.begin(), dense.end(), order_.end() - static_cast<std::ptrdiff_t>(dense.size()));
    dissect(std::move(ids), 0, 0);
  }

 private:
  int label(int v) { return std::atomic_ref<int>(label_[v]).load(std::memory_order_relaxed); }
  void set_label(int v, int lab) {
    std::atomic_ref<int>(label_[v]).store(lab, std::memory_order_relaxed);
  }
  int fresh_label() { return next_label_.fetch_add(1, std::memory_order_relaxed); }

  void emit(const std::vector<int>& ids, std::size_t offset) {
    std::copy(ids.begin(), ids.end(), order_.begin() + static_cast<std::ptrdiff_t>(offset));
  }

  // Breadth-first search from `root` through the vertices labelled `lab`: `queue` gets them in
  // order, level_ their distances (reset_levels() undoes that). Returns the number of levels.
  int search(int root, int lab, std::vector<int>& queue) {
    queue.clear();
    queue.push_back(root);
    level_[root] = 0;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const int v = queue[head];
      for (int k = xadj_[v]; k < xadj_[v + 1]; ++k) {
        const int w = adj_[k];
        if (label(w) == lab && level_[w] < 0) {
          level_[w] = level_[v] + 1;
          queue.push_back(w);
        }
      }
    }
    return level_[queue.back()] + 1;
  }
  void reset_levels(const std::vector<int>& queue) {
    for (int v : queue) level_[v] = -1;
  }
  int degree_within(int v, int lab) {
    int d = 0;
    for (int k = xadj_[v]; k < xadj_[v + 1]; ++k) d += label(adj_[k]) == lab;
    return d;
  }

  // Runs the dissections of `parts` (each with its label and offset), large ones as tasks.
  void dissect_all(std::vector<std::pair<std::vector<int>, int>> parts, std::size_t offset) {
    tbb::task_group tasks;
    for (auto& [ids, lab] : parts) {
      const std::size_t size = ids.size();
      if (size >= kParallelSize) {
        // `parts` outlives the task: wait() is below.
        tasks.run(
            [this, &part = ids, lab = lab, offset] { dissect(std::move(part), lab, offset); });
      } else {
        dissect(std::move(ids), lab, offset);
      }
      offset += size;
    }
    tasks.wait();
  }

  // Orders the vertices `ids` (all labelled `lab`) into order_[offset, offset + ids.size()).
  void dissect(std::vector<int> ids, int lab, std::size_t offset) {
    if (ids.size() <= static_cast<std::size_t>(opt_.leaf_size)) return emit(ids, offset);
    std::vector<int> queue;
    queue.reserve(ids.size());
    int depth = search(ids[0], lab, queue);
    if (queue.size() < ids.size()) return split_components(std::move(ids), lab, offset, queue);
    for (int pass = 0; pass < opt_.peripheral_passes; ++pass) {
      // A vertex of least degree in the last level is the next root.
      int root = queue.back(), least = degree_within(root, lab);
      for (auto it = queue.rbegin(); it != queue.rend() && level_[*it] == depth - 1; ++it) {
        const int d = degree_within(*it, lab);
        if (d < least) least = d, root = *it;
      }
      reset_levels(queue);
      const int next = search(root, lab, queue);
      if (queue.size() != ids.size()) {  // cannot happen on a symmetric graph: keep the order
        reset_levels(queue);
        return emit(ids, offset);
      }
      if (next <= depth) break;
      depth = next;
    }
    std::vector<std::size_t> count(depth, 0);
    for (int v : queue) ++count[level_[v]];
    const std::size_t least_side =
        static_cast<std::size_t>(std::ceil(opt_.min_balance * static_cast<double>(queue.size())));
    int cut = -1;
    std::size_t below = 0;
    for (int k = 0; k < depth; ++k) {
      const std::size_t above = queue.size() - below - count[k];
      if (below >= least_side && above >= least_side && (cut < 0 || count[k] < count[cut])) cut = k;
      below += count[k];
    }
    const bool balanced = cut >= 0;
    if (!balanced) {
      below = 0;
      for (cut = 0; cut + 1 < depth && below + count[cut] <= queue.size() / 2; ++cut)
        below += count[cut];
    }
    if (cut <= 0 || cut >= depth - 1) {  // no level separates: a clique, a star
      reset_levels(queue);
      return emit(ids, offset);
    }
    std::vector<int> low, high, separator;
    for (int v : queue) {
      const int k = level_[v];
      if (k < cut) {
        low.push_back(v);
      } else if (k > cut) {
        high.push_back(v);
      } else {
        // Thinning: a separator vertex with no neighbour above it joins the part below (only
        // when the cut is balanced, which keeps the part below at most 1 - min_balance).
        bool up = !balanced;
        for (int j = xadj_[v]; j < xadj_[v + 1] && !up; ++j) {
          const int w = adj_[j];
          up = label(w) == lab && level_[w] == cut + 1;
        }
        (up ? separator : low).push_back(v);
      }
    }
    reset_levels(queue);
    ids = {};
    queue = {};
    for (int v : separator) set_label(v, kSeparator);
    const int low_label = fresh_label(), high_label = fresh_label();
    for (int v : low) set_label(v, low_label);
    for (int v : high) set_label(v, high_label);
    emit(separator, offset + low.size() + high.size());
    std::vector<std::pair<std::vector<int>, int>> parts;
    parts.emplace_back(std::move(low), low_label);
    parts.emplace_back(std::move(high), high_label);
    dissect_all(std::move(parts), offset);
  }

  // `ids` (labelled `lab`) is not connected; `first` is the component of ids[0], just searched.
  void split_components(std::vector<int> ids, int lab, std::size_t offset,
                        std::vector<int>& first) {
    reset_levels(first);
    std::vector<std::pair<std::vector<int>, int>> parts;
    const int first_label = fresh_label();
    for (int v : first) set_label(v, first_label);
    parts.emplace_back(std::move(first), first_label);
    for (int s : ids) {
      if (label(s) != lab) continue;
      const int component = fresh_label();
      std::vector<int> members{s};
      set_label(s, component);
      for (std::size_t head = 0; head < members.size(); ++head) {
        const int v = members[head];
        for (int k = xadj_[v]; k < xadj_[v + 1]; ++k)
          if (label(adj_[k]) == lab) {
            set_label(adj_[k], component);
            members.push_back(adj_[k]);
          }
      }
      parts.emplace_back(std::move(members), component);
    }
    dissect_all(std::move(parts), offset);
  }

  const std::vector<int>& xadj_;
  const std::vector<int>& adj_;
  const NestedDissectionOptions& opt_;
  std::vector<int>& order_;
  std::vector<int> label_;
  std::vector<int> level_;
  std::atomic<int> next_label_{1};
};

void check_options(const NestedDissectionOptions& o) {
  if (o.leaf_size < 1 || !(o.min_balance >= 0.1 && o.min_balance < 0.5) || o.peripheral_passes < 0)
    throw InvalidInput(fmt::format(
        "nested_dissection_order: leaf_size {} (at least 1), min_balance {} (in [0.1, 0.5)), "
        "peripheral_passes {} (at least 0)",
        o.leaf_size, o.min_balance, o.peripheral_passes));
}

}  // namespace

std::vector<int> nested_dissection_order(const std::vector<int>& xadj,
                                         const std::vector<int>& adjncy,
                                         const NestedDissectionOptions& options) {
  check_options(options);
  if (xadj.empty() || xadj.front() != 0 || xadj.back() != static_cast<int>(adjncy.size()))
    throw InvalidInput("nested_dissection_order: xadj must start at 0 and end at adjncy's size");
  if (xadj.size() - 1 > kMaxVertices || adjncy.size() > static_cast<std::size_t>(INT32_MAX))
    throw InvalidInput(
        fmt::format("nested_dissection_order: {} vertices and {} entries is too many",
                    xadj.size() - 1, adjncy.size()));
  const int n = static_cast<int>(xadj.size()) - 1;
  // xadj first, whole: a decrease followed by a rise would send the scan below past adjncy's end.
  for (int v = 0; v < n; ++v)
    if (xadj[v + 1] < xadj[v])
      throw InvalidInput(fmt::format("nested_dissection_order: xadj decreases at vertex {}", v));
  for (int v = 0; v < n; ++v) {
    for (int k = xadj[v]; k < xadj[v + 1]; ++k)
      if (adjncy[k] < 0 || adjncy[k] >= n || adjncy[k] == v)
        throw InvalidInput(fmt::format(
            "nested_dissection_order: vertex {} has neighbour {} (a self-loop or out of 0..{})", v,
            adjncy[k], n - 1));
  }
  // Each edge at both ends: a one-sided entry would make searches from different roots reach
  // different vertices.
  std::vector<int> sorted(adjncy);
  for (int v = 0; v < n; ++v) std::sort(sorted.begin() + xadj[v], sorted.begin() + xadj[v + 1]);
  for (int v = 0; v < n; ++v)
    for (int k = xadj[v]; k < xadj[v + 1]; ++k) {
      const int w = adjncy[k];
      if (!std::binary_search(sorted.begin() + xadj[w], sorted.begin() + xadj[w + 1], v))
        throw InvalidInput(fmt::format(
            "nested_dissection_order: vertex {} lists neighbour {}, which does not list it", v, w));
    }
  sorted = {};
  std::vector<int> order(n);
  Dissector(xadj, adjncy, options, order).run();
  return order;
}

template <class StorageIndex>
std::vector<int> nested_dissection_order(
    const Eigen::SparseMatrix<double, Eigen::ColMajor, StorageIndex>& A,
    const NestedDissectionOptions& options) {
  check_options(options);
  if (A.rows() != A.cols())
    throw InvalidInput(fmt::format("nested_dissection_order: the matrix is {}x{}, not square",
                                   A.rows(), A.cols()));
  if (A.rows() > static_cast<Eigen::Index>(kMaxVertices) ||
      A.nonZeros() > static_cast<Eigen::Index>(INT32_MAX / 2))
    throw InvalidInput(fmt::format(
        "nested_dissection_order: {} rows and {} stored entries is too many (at most {} and {})",
        A.rows(), A.nonZeros(), kMaxVertices, INT32_MAX / 2));
  const int n = static_cast<int>(A.rows());
  // Symmetrize the pattern: an edge for each stored off-diagonal entry, at both ends, then drop
  // the repeats where both triangles are stored.
  std::vector<int> degree(n + 1, 0);
  using It = typename Eigen::SparseMatrix<double, Eigen::ColMajor, StorageIndex>::InnerIterator;
  for (int j = 0; j < n; ++j)
    for (It it(A, j); it; ++it)
      if (it.row() != j) ++degree[j], ++degree[it.row()];
  std::vector<int> start(n + 1, 0);
  for (int v = 0; v < n; ++v) start[v + 1] = start[v] + degree[v];
  std::vector<int> adj(start[n]);
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int j = 0; j < n; ++j)
    for (It it(A, j); it; ++it)
      if (const int i = static_cast<int>(it.row()); i != j) adj[fill[j]++] = i, adj[fill[i]++] = j;
  std::vector<int> xadj(n + 1, 0), adjncy;
  adjncy.reserve(adj.size());
  for (int v = 0; v < n; ++v) {
    auto first = adj.begin() + start[v], last = adj.begin() + start[v + 1];
    std::sort(first, last);
    for (auto it = first; it != last; ++it)
      if (it == first || *it != *(it - 1)) adjncy.push_back(*it);
    xadj[v + 1] = static_cast<int>(adjncy.size());
  }
  adj = {};
  std::vector<int> order(n);
  Dissector(xadj, adjncy, options, order).run();
  return order;
}

template std::vector<int> nested_dissection_order<int>(
    const Eigen::SparseMatrix<double, Eigen::ColMajor, int>&, const NestedDissectionOptions&);
template std::vector<int> nested_dissection_order<long>(
    const Eigen::SparseMatrix<double, Eigen::ColMajor, long>&, const NestedDissectionOptions&);

}  // namespace ricci
