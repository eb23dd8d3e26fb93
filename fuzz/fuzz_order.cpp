// libFuzzer target for the fill-reducing orderings (linalg/nested_dissection.hpp) and the
// Cholesky factorization that uses them (linalg/sparse_cholesky.hpp): a graph made from the input
// bytes, up to 6000 vertices (above SparseCholesky's threshold for trying the dissection) in
// shapes that stress the level structures: grids, paths, stars (dense vertices), cliques,
// isolated vertices, random edges, several components. The order must be a permutation; the
// compressed-graph form must refuse malformed input with InvalidInput; the factorization of the
// graph Laplacian plus I, under each ordering, must solve it to 1e-10. Anything else is a bug.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <utility>
#include <vector>

#include "fuzz_meshes.hpp"
#include "ricci/error.hpp"
#include "ricci/linalg/nested_dissection.hpp"
#include "ricci/linalg/sparse_cholesky.hpp"

namespace {

// Two bytes: 0 .. modulo-1 for moduli beyond a byte's range.
int wide(ricci::fuzz::Bytes& in, int modulo) {
  const int hi = in.next(256);
  return (hi * 256 + in.next(256)) % modulo;
}

void check_permutation(const std::vector<int>& p, int n) {
  if (static_cast<int>(p.size()) != n) std::abort();
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  for (int v : p) {
    if (v < 0 || v >= n || seen[static_cast<std::size_t>(v)]) std::abort();
    seen[static_cast<std::size_t>(v)] = 1;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ricci;
  fuzz::Bytes in{data, size};
  const int n = 1 + wide(in, 6000);
  std::vector<std::pair<int, int>> edges;
  const int pieces = 1 + in.next(6);
  for (int piece = 0; piece < pieces; ++piece) {
    const int first = wide(in, n), kind = in.next(6), count = 1 + wide(in, n);
    const int last = std::min(n, first + count);
    switch (kind) {
      case 0: {  // a grid of the given width over [first, last)
        const int w = 1 + in.next(100);
        for (int v = first; v < last; ++v) {
          if ((v - first) % w + 1 < w && v + 1 < last) edges.emplace_back(v, v + 1);
          if (v + w < last) edges.emplace_back(v, v + w);
        }
        break;
      }
      case 1:  // a path
        for (int v = first; v + 1 < last; ++v) edges.emplace_back(v, v + 1);
        break;
      case 2:  // a star
        for (int v = first + 1; v < last; ++v) edges.emplace_back(first, v);
        break;
      case 3:  // a clique, at most 60 vertices
        for (int a = first; a < std::min(last, first + 60); ++a)
          for (int b = a + 1; b < std::min(last, first + 60); ++b) edges.emplace_back(a, b);
        break;
      case 4: {  // random edges among at most 400 vertices (a random graph fills densely)
        const int span = std::min(last, first + 400) - first;
        for (int k = 0; k < count && k < 2000; ++k)
          edges.emplace_back(first + wide(in, span), first + wide(in, span));
        break;
      }
      default:  // nothing: isolated vertices
        break;
    }
  }
  std::vector<std::vector<int>> adjacency(static_cast<std::size_t>(n));
  std::vector<Eigen::Triplet<double>> t;
  for (int v = 0; v < n; ++v) t.emplace_back(v, v, 1.0);
  for (auto [a, b] : edges) {
    if (a == b) continue;
    adjacency[static_cast<std::size_t>(a)].push_back(b);
    adjacency[static_cast<std::size_t>(b)].push_back(a);
    t.emplace_back(a, b, -1.0);
    t.emplace_back(b, a, -1.0);
    t.emplace_back(a, a, 1.0);
    t.emplace_back(b, b, 1.0);
  }
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());  // repeated edges sum: still a Laplacian plus I

  NestedDissectionOptions options;
  options.leaf_size = 1 + in.next(64);
  options.min_balance = 0.1 + 0.39 * in.next(100) / 100.0;
  options.peripheral_passes = in.next(4);
  check_permutation(nested_dissection_order(A, options), n);

  // The compressed form, possibly corrupted by one byte: refused with InvalidInput, or ordered.
  std::vector<int> xadj(1, 0), adjncy;
  for (const auto& list : adjacency) {
    adjncy.insert(adjncy.end(), list.begin(), list.end());
    xadj.push_back(static_cast<int>(adjncy.size()));
  }
  if (in.next(4) == 0)  // or xadj
    xadj[static_cast<std::size_t>(wide(in, n + 1))] =
        wide(in, 2 * static_cast<int>(adjncy.size()) + 2) - 1;
  if (in.next(2) && !adjncy.empty())
    adjncy[static_cast<std::size_t>(wide(in, static_cast<int>(adjncy.size())))] =
        wide(in, n + 2) - 1;
  try {
    check_permutation(nested_dissection_order(xadj, adjncy, options), n);
  } catch (const InvalidInput&) {
  }

  Eigen::VectorXd b(n);
  for (int v = 0; v < n; ++v) b[v] = std::sin(1.0 + v);
  for (Ordering ordering : {Ordering::automatic, Ordering::nested_dissection, Ordering::amd}) {
    if (n > 2000 && ordering != Ordering::automatic) continue;  // keep a run short
    SparseCholesky chol(ordering);
    if (!chol.factorize(A)) std::abort();  // a Laplacian plus I is positive definite
    const Eigen::VectorXd x = chol.solve(b);
    if (!x.allFinite() || (A * x - b).norm() > 1e-10 * b.norm()) std::abort();
  }
  return 0;
}
