#include "ricci/flow/hessian_assembly.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "ricci/error.hpp"
#include "ricci/geometry/triangle.hpp"

namespace ricci {

HessianAssembler::HessianAssembler(const SurfaceMesh& mesh, const std::vector<int>& row_of,
                                   int unknowns)
    : row_of_(row_of), edge_slot_(static_cast<std::size_t>(mesh.num_edges()), -1) {
  // Column c holds its diagonal, then the rows r > c of its neighbours, sorted and distinct.
  // Built in parallel: the rows land in their columns in any order, and each column is then
  // sorted, so the pattern does not depend on the threads.
  const auto n = static_cast<std::size_t>(unknowns);
  const int ne = mesh.num_edges();
  auto ends = [&](int e, int& lo, int& hi) {
    const Halfedge h = SurfaceMesh::halfedge(Edge(e));
    const int a = row_of_[static_cast<std::size_t>(mesh.tail(h).idx)];
    const int b = row_of_[static_cast<std::size_t>(mesh.tip(h).idx)];
    lo = std::min(a, b);
    hi = std::max(a, b);
    return lo >= 0 && lo != hi;
  };
  auto over_edges = [ne](auto&& body) {
    tbb::parallel_for(tbb::blocked_range<int>(0, ne, 8192), [&](const tbb::blocked_range<int>& r) {
      for (int e = r.begin(); e != r.end(); ++e) body(e);
    });
  };
  auto over_columns = [n](auto&& body) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t c = r.begin(); c != r.end(); ++c) body(c);
                      });
  };
  std::vector<int> start(n + 1, 0);  // first the count of each column's off-diagonal rows
  over_edges([&](int e) {
    int lo = 0, hi = 0;
    if (ends(e, lo, hi))
      std::atomic_ref<int>(start[static_cast<std::size_t>(lo) + 1])
          .fetch_add(1, std::memory_order_relaxed);
  });
  for (std::size_t c = 0; c < n; ++c) start[c + 1] += start[c] + 1;
  std::vector<int> rows(static_cast<std::size_t>(start[n]));
  std::vector<int> fill(n);
  over_columns([&](std::size_t c) {
    rows[static_cast<std::size_t>(start[c])] = static_cast<int>(c);
    fill[c] = start[c] + 1;
  });
  over_edges([&](int e) {
    int lo = 0, hi = 0;
    if (!ends(e, lo, hi)) return;
    const int at = std::atomic_ref<int>(fill[static_cast<std::size_t>(lo)])
                       .fetch_add(1, std::memory_order_relaxed);
    rows[static_cast<std::size_t>(at)] = hi;
  });
  std::vector<int>().swap(fill);
  const std::size_t edge_entries = static_cast<std::size_t>(start[n]) - n;
  // Sort and deduplicate each column in place, then compact the columns into the matrix.
  std::vector<int> outer(n + 1, 0);
  over_columns([&](std::size_t c) {
    const auto b = rows.begin() + start[c], e = rows.begin() + start[c + 1];
    std::sort(b + 1, e);
    outer[c + 1] = static_cast<int>(std::unique(b, e) - b);
  });
  for (std::size_t c = 0; c < n; ++c) outer[c + 1] += outer[c];
  const auto nnz = static_cast<std::size_t>(outer[n]);
  lower_ = Eigen::SparseMatrix<double>(unknowns, unknowns);
  lower_.resizeNonZeros(static_cast<Eigen::Index>(nnz));
  int* inner = lower_.innerIndexPtr();
  std::copy(outer.begin(), outer.end(), lower_.outerIndexPtr());
  over_columns([&](std::size_t c) {
    std::copy(rows.begin() + start[c], rows.begin() + start[c] + (outer[c + 1] - outer[c]),
              inner + outer[c]);
    std::fill(lower_.valuePtr() + outer[c], lower_.valuePtr() + outer[c + 1], 0.0);
  });
  over_edges([&](int e) {
    int lo = 0, hi = 0;
    if (!ends(e, lo, hi)) return;
    const int* first = inner + outer[static_cast<std::size_t>(lo)];
    const int* last = inner + outer[static_cast<std::size_t>(lo) + 1];
    edge_slot_[static_cast<std::size_t>(e)] =
        static_cast<int>(std::lower_bound(first, last, hi) - inner);
  });
  std::atomic<bool> loop{false};
  over_edges([&](int e) {
    const Halfedge h = SurfaceMesh::halfedge(Edge(e));
    if (mesh.tail(h) == mesh.tip(h)) loop.store(true, std::memory_order_relaxed);
  });
  simple_ = !loop && edge_entries == nnz - n;
}

void HessianAssembler::fill_cotangent(const SurfaceMesh& mesh, const MetricState& state) {
  double* value = lower_.valuePtr();
  const int* outer = lower_.outerIndexPtr();
  // w_e: half the cotangents of the angles opposite e, in the faces on its sides.
  auto weight = [&](Edge e) {
    double w = 0;
    for (const Halfedge h : {SurfaceMesh::halfedge(e), SurfaceMesh::twin(SurfaceMesh::halfedge(e))}) {
      if (mesh.is_boundary(h)) continue;
      const Halfedge n = mesh.next(h), p = mesh.next(n);
      const Lengths3 l = {state.length[e], state.length[SurfaceMesh::edge(n)],
                          state.length[SurfaceMesh::edge(p)]};
      w += 0.5 * euclidean_cotangent(l, 0);
    }
    return w;
  };
  // The entries below the diagonal, one edge each; then each diagonal from its vertex's edges
  // (those to held vertices, which have no entry, weighed again), in their order around it.
  tbb::parallel_for(tbb::blocked_range<int>(0, mesh.num_edges(), 8192),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int e = r.begin(); e != r.end(); ++e)
                        if (const int slot = edge_slot_[static_cast<std::size_t>(e)]; slot >= 0)
                          value[slot] = -weight(Edge(e));
                    });
  tbb::parallel_for(
      tbb::blocked_range<int>(0, mesh.num_vertices(), 4096), [&](const tbb::blocked_range<int>& r) {
        for (int v = r.begin(); v != r.end(); ++v) {
          const int c = row_of_[static_cast<std::size_t>(v)];
          if (c < 0) continue;
          double diagonal = 0;
          mesh.for_each_outgoing(Vertex(v), [&](Halfedge h) {
            const Edge e = SurfaceMesh::edge(h);
            const int slot = edge_slot_[static_cast<std::size_t>(e.idx)];
            diagonal += slot >= 0 ? -value[slot] : weight(e);
          });
          value[outer[c]] = diagonal;
        }
      });
}

void HessianAssembler::fill(const SurfaceMesh& mesh, const MetricState& state, Geometry geometry) {
  if (static_cast<std::size_t>(mesh.num_edges()) != edge_slot_.size() ||
      static_cast<std::size_t>(mesh.num_vertices()) != row_of_.size() ||
      state.length.size() != edge_slot_.size())
    throw InvalidInput(fmt::format(
        "HessianAssembler::fill: a mesh of {} vertices and {} edges (state: {} edges) for a "
        "pattern of {} vertices and {} edges",
        mesh.num_vertices(), mesh.num_edges(), state.length.size(), row_of_.size(),
        edge_slot_.size()));
  if (cotangent_path(state, geometry)) return fill_cotangent(mesh, state);
  double* value = lower_.valuePtr();
  const int* outer = lower_.outerIndexPtr();
  std::fill(value, value + lower_.nonZeros(), 0.0);
  // Blocks of a chunk of faces in parallel, then summed into the entries in order (the sum is
  // then the same whatever the thread count).
  constexpr int chunk = 1 << 15;  // 2.4 MB of blocks at a time
  blocks_.resize(9 * static_cast<std::size_t>(std::min(chunk, mesh.num_faces())));
  for (int f0 = 0; f0 < mesh.num_faces(); f0 += chunk) {
    const int f1 = std::min(mesh.num_faces(), f0 + chunk);
    tbb::parallel_for(tbb::blocked_range<int>(f0, f1, 1024), [&](const tbb::blocked_range<int>& r) {
      for (int f = r.begin(); f != r.end(); ++f) {
        const FaceHessianBlock b = curvature_hessian_block(mesh, state, geometry, Face(f));
        double* out = &blocks_[9 * static_cast<std::size_t>(f - f0)];
        for (int i = 0; i < 3; ++i)
          for (int m = 0; m < 3; ++m) out[3 * i + m] = b.block(i, m);
      }
    });
    for (int f = f0; f < f1; ++f) {
      const double* b = &blocks_[9 * static_cast<std::size_t>(f - f0)];
      Halfedge h[3];
      h[0] = mesh.halfedge(Face(f));
      h[1] = mesh.next(h[0]);
      h[2] = mesh.next(h[1]);
      int r[3];
      for (int k = 0; k < 3; ++k) r[k] = row_of_[static_cast<std::size_t>(mesh.tail(h[k]).idx)];
      for (int i = 0; i < 3; ++i) {
        if (r[i] < 0) continue;
        for (int m = 0; m < 3; ++m) {
          if (r[m] < 0 || r[i] < r[m]) continue;
          if (r[i] == r[m]) {
            value[outer[r[i]]] += b[3 * i + m];  // the diagonal leads its column
            continue;
          }
          // The edge between corners i and m: h[i] when m follows i, else h[m].
          const Edge e = SurfaceMesh::edge(m == (i + 1) % 3 ? h[i] : h[m]);
          value[edge_slot_[static_cast<std::size_t>(e.idx)]] += b[3 * i + m];
        }
      }
    }
  }
}

void HessianAssembler::multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  y.setZero(lower_.rows());
  const int* outer = lower_.outerIndexPtr();
  const int* inner = lower_.innerIndexPtr();
  const double* value = lower_.valuePtr();
  for (Eigen::Index c = 0; c < lower_.outerSize(); ++c) {
    double yc = 0;
    const double xc = x[c];
    for (int k = outer[c]; k < outer[c + 1]; ++k) {
      const int r = inner[k];
      if (r == c) {
        yc += value[k] * xc;
      } else {
        y[r] += value[k] * xc;
        yc += value[k] * x[r];
      }
    }
    y[c] += yc;
  }
}

}  // namespace ricci
