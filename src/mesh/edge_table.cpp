#include "edge_table.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <utility>

namespace ricci::detail {

EdgeTable build_edge_table(int num_vertices, std::span<const Triangle> faces) {
  const int nf = static_cast<int>(faces.size());
  EdgeTable table;
  table.side_edge.assign(3 * static_cast<std::size_t>(nf), -1);

  // Bucket each side by its smaller vertex.
  std::vector<int> bucket_start(static_cast<std::size_t>(num_vertices) + 1, 0);
  for (int f = 0; f < nf; ++f) {
    if (!face_is_proper(faces[f], num_vertices)) continue;
    for (int k = 0; k < 3; ++k) ++bucket_start[std::min(faces[f][k], faces[f][(k + 1) % 3]) + 1];
  }
  for (int v = 0; v < num_vertices; ++v) bucket_start[v + 1] += bucket_start[v];
  std::vector<std::pair<int, int>> bucket(static_cast<std::size_t>(bucket_start.back()));
  std::vector<int> fill(bucket_start.begin(), bucket_start.end() - 1);
  for (int f = 0; f < nf; ++f) {
    if (!face_is_proper(faces[f], num_vertices)) continue;
    for (int k = 0; k < 3; ++k) {
      const int a = faces[f][k], b = faces[f][(k + 1) % 3];
      bucket[fill[std::min(a, b)]++] = {std::max(a, b), 3 * f + k};
    }
  }

  // Per vertex, in parallel: sort its bucket and count its distinct edges; then the edges are
  // numbered in vertex order and the table filled, in parallel again. Sides keep their sorted
  // bucket positions, so the table is the one a serial pass would build.
  std::vector<int> edges_at(static_cast<std::size_t>(num_vertices) + 1, 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, num_vertices, 4096),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int v = r.begin(); v != r.end(); ++v) {
                        const auto first = bucket.begin() + bucket_start[v];
                        const auto last = bucket.begin() + bucket_start[v + 1];
                        std::sort(first, last);
                        int distinct = 0;
                        for (auto it = first; it != last; ++it)
                          distinct += it == first || it->first != (it - 1)->first;
                        edges_at[static_cast<std::size_t>(v) + 1] = distinct;
                      }
                    });
  for (int v = 0; v < num_vertices; ++v) edges_at[v + 1] += edges_at[v];
  const int ne = edges_at.back();
  table.edges.resize(static_cast<std::size_t>(ne));
  table.offsets.resize(static_cast<std::size_t>(ne) + 1);
  table.sides.resize(bucket.size());
  table.offsets.back() = static_cast<int>(bucket.size());
  tbb::parallel_for(
      tbb::blocked_range<int>(0, num_vertices, 4096), [&](const tbb::blocked_range<int>& r) {
        for (int v = r.begin(); v != r.end(); ++v) {
          int e = edges_at[v] - 1;
          for (int k = bucket_start[v]; k < bucket_start[v + 1]; ++k) {
            const auto [hi, side] = bucket[static_cast<std::size_t>(k)];
            if (k == bucket_start[v] || hi != bucket[static_cast<std::size_t>(k) - 1].first) {
              ++e;
              table.edges[static_cast<std::size_t>(e)] = {v, hi};
              table.offsets[static_cast<std::size_t>(e)] = k;
            }
            table.sides[static_cast<std::size_t>(k)] = side;
            table.side_edge[static_cast<std::size_t>(side)] = e;
          }
        }
      });
  return table;
}

}  // namespace ricci::detail

namespace ricci::detail {

Orientation orient_consistently(std::span<const Triangle> faces, const EdgeTable& table) {
  const int nf = static_cast<int>(faces.size());
  Orientation out;
  out.flip.assign(nf, 0);
  out.component.assign(nf, -1);
  std::vector<int> queue;
  for (int seed = 0; seed < nf; ++seed) {
    if (out.component[seed] >= 0 || table.side_edge[3 * seed] < 0) continue;
    const int c = static_cast<int>(out.orientable.size());
    out.orientable.push_back(1);
    out.component[seed] = c;
    queue.assign(1, seed);
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const int f = queue[q];
      for (int k = 0; k < 3; ++k) {
        const int e = table.side_edge[3 * f + k];
        if (table.num_sides(e) != 2) continue;
        const auto sides = table.sides_of(e);
        const int other = sides[0] == 3 * f + k ? sides[1] : sides[0];
        const int g = other / 3;
        // Two sides agree when they run in opposite directions; relative to f's final
        // orientation, g must be flipped iff (same direction) xor (f flipped).
        const bool same_dir = side_tail(faces, other) == side_tail(faces, 3 * f + k);
        const char want = static_cast<char>(same_dir != static_cast<bool>(out.flip[f]));
        if (out.component[g] < 0) {
          out.component[g] = c;
          out.flip[g] = want;
          queue.push_back(g);
        } else if (out.flip[g] != want) {
          out.orientable[c] = 0;
        }
      }
    }
  }
  return out;
}

}  // namespace ricci::detail

namespace ricci::detail {

std::vector<int> corner_fans(std::span<const Triangle> faces, const EdgeTable& table) {
  const int nc = 3 * static_cast<int>(faces.size());
  UnionFind uf(nc);
  auto tail_corner = [](int s) { return s; };
  auto tip_corner = [](int s) { return 3 * (s / 3) + (s % 3 + 1) % 3; };
  for (int e = 0; e < table.num_edges(); ++e) {
    const auto sides = table.sides_of(e);
    for (std::size_t i = 1; i < sides.size(); ++i) {
      const int a = sides[0], b = sides[i];
      if (side_tail(faces, a) == side_tail(faces, b)) {
        uf.unite(tail_corner(a), tail_corner(b));
        uf.unite(tip_corner(a), tip_corner(b));
      } else {
        uf.unite(tail_corner(a), tip_corner(b));
        uf.unite(tip_corner(a), tail_corner(b));
      }
    }
  }
  std::vector<int> root(static_cast<std::size_t>(nc), -1);
  for (int c = 0; c < nc; ++c)
    if (table.side_edge[c] >= 0) root[c] = uf.find(c);
  return root;
}

}  // namespace ricci::detail
