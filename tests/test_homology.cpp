// Tree-cotree homology bases (topology/homology.hpp): 2g loops based at the root, a cut graph
// that leaves a disk, shortest loops under the metric, and closed 1-forms integrated over them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <numbers>
#include <queue>

#include "fixtures.hpp"
#include "ricci/error.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/topology/homology.hpp"
#include "ricci/topology/shortest_paths.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

// Checks the loops are closed paths through the root and that cutting along the cut graph leaves
// one disk: faces connected across uncut edges, and V' - E' + F = 1 for the cut surface.
void expect_valid_basis(const SurfaceMesh& m, const HomologyBasis& b, int genus) {
  ASSERT_EQ(static_cast<int>(b.loops.size()), 2 * genus);
  for (const auto& loop : b.loops) {
    ASSERT_FALSE(loop.empty());
    EXPECT_EQ(m.tail(loop.front()), b.root);
    EXPECT_EQ(m.tip(loop.back()), b.root);
    for (std::size_t i = 0; i + 1 < loop.size(); ++i) EXPECT_EQ(m.tip(loop[i]), m.tail(loop[i + 1]));
  }
  // Faces connected across uncut edges.
  std::vector<int> seen(static_cast<std::size_t>(m.num_faces()), 0), stack = {0};
  seen[0] = 1;
  int reached = 1;
  while (!stack.empty()) {
    const Face f(stack.back());
    stack.pop_back();
    const Halfedge h0 = m.halfedge(f);
    for (Halfedge h : {h0, m.next(h0), m.next(m.next(h0))}) {
      if (b.cut[SurfaceMesh::edge(h)]) continue;
      const Face g = m.face(SurfaceMesh::twin(h));
      if (!seen[g.idx]) {
        seen[g.idx] = 1;
        ++reached;
        stack.push_back(g.idx);
      }
    }
  }
  EXPECT_EQ(reached, m.num_faces());
  // Euler characteristic of the cut surface: each cut edge is doubled; a vertex of the cut graph
  // of degree d there becomes d copies (d >= 1), others stay one.
  int cut_edges = 0;
  std::vector<int> degree(static_cast<std::size_t>(m.num_vertices()), 0);
  for (Edge e : m.edges())
    if (b.cut[e]) {
      ++cut_edges;
      const Halfedge h = SurfaceMesh::halfedge(e);
      ++degree[m.tail(h).idx];
      ++degree[m.tip(h).idx];
    }
  int vertices = 0;
  for (Vertex v : m.vertices()) vertices += std::max(1, degree[v.idx]);
  EXPECT_EQ(vertices - (m.num_edges() + cut_edges) + m.num_faces(), 1);
}

TEST(Homology, TorusHasTwoLoopsAndTheShortestIsAMeridian) {
  const int n = 40, m = 20;
  const double R = 2, r = 1;
  const TriangleMesh t = test::torus(n, m, R, r);
  const SurfaceMesh mesh(t);
  const HomologyBasis b = homology_basis(mesh, edge_lengths(mesh, t.positions));
  expect_valid_basis(mesh, b, 1);
  // Through vertex 0 (on the outer equator) the shortest non-contractible loop is the meridian
  // polygon: m chords of the tube circle.
  const double meridian = m * 2 * r * std::sin(std::numbers::pi / m);
  EXPECT_NEAR(*std::min_element(b.loop_lengths.begin(), b.loop_lengths.end()), meridian, 1e-9);
}

TEST(Homology, DoubleTorusHasFourLoops) {
  const TriangleMesh t = read_mesh(test::data_dir() / "double-torus.obj").mesh;
  const SurfaceMesh mesh(t);
  expect_valid_basis(mesh, homology_basis(mesh, edge_lengths(mesh, t.positions)), 2);
}

TEST(Homology, SphereHasNone) {
  const TriangleMesh t = test::tetrahedron();
  const SurfaceMesh mesh(t);
  const HomologyBasis b = homology_basis(mesh, edge_lengths(mesh, t.positions));
  EXPECT_TRUE(b.loops.empty());
}

TEST(Homology, ExactOneFormsHaveZeroPeriods) {
  // omega(h) = f(tip) - f(tail) is exact: its integral over any closed loop vanishes.
  const TriangleMesh t = read_mesh(test::data_dir() / "double-torus.obj").mesh;
  const SurfaceMesh mesh(t);
  const HomologyBasis b = homology_basis(mesh, edge_lengths(mesh, t.positions));
  auto f = [&](Vertex v) { return std::sin(3 * t.positions[v.idx].x()) + t.positions[v.idx].y(); };
  for (const auto& loop : b.loops)
    EXPECT_NEAR(integrate<double>(loop, [&](Halfedge h) { return f(mesh.tip(h)) - f(mesh.tail(h)); }),
                0, 1e-12);
}

TEST(Homology, RefusesSurfacesWithBoundary) {
  const TriangleMesh t = test::grid(3, 3);
  const SurfaceMesh mesh(t);
  EXPECT_THROW(homology_basis(mesh, edge_lengths(mesh, t.positions)), TopologyError);
}

TEST(ShortestPaths, PathToFollowsTheTree) {
  const TriangleMesh t = test::grid(5, 5);
  const SurfaceMesh mesh(t);
  const EdgeData<double> l = edge_lengths(mesh, t.positions);
  const ShortestPaths sp = shortest_paths(mesh, l, {Vertex(0)});
  const std::vector<Halfedge> p = path_to(mesh, sp, Vertex(35));  // the far corner (5, 5)
  double len = 0;
  for (Halfedge h : p) len += l[SurfaceMesh::edge(h)];
  EXPECT_NEAR(len, sp.dist[35], 1e-15);
  EXPECT_NEAR(len, std::sqrt(2.0), 1e-12);  // along the diagonals of the grid
  EXPECT_EQ(mesh.tail(p.front()).idx, 0);
  EXPECT_EQ(mesh.tip(p.back()).idx, 35);
}

// Against Bellman-Ford on a torus with random lengths, from two sources: the same distances, a
// tree along which each vertex's distance is its parent's plus the edge, and an early stop that
// settles the stop vertex at its distance with every nearer vertex already settled.
TEST(ShortestPaths, AgreeWithBellmanFordAndStopEarly) {
  const TriangleMesh t = test::torus(17, 11);
  const SurfaceMesh mesh(t);
  EdgeData<double> l(static_cast<std::size_t>(mesh.num_edges()), 0.0);
  std::uint64_t state = 12345;
  for (double& x : l.raw()) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    x = 0.1 + static_cast<double>(state >> 11) / 9007199254740992.0;  // in [0.1, 1.1)
  }
  const std::vector<Vertex> sources = {Vertex(3), Vertex(100)};
  // Bellman-Ford over the edges of finite length (shortest_paths skips the others).
  auto bellman_ford = [&](const EdgeData<double>& lengths) {
    std::vector<double> d(static_cast<std::size_t>(mesh.num_vertices()),
                          std::numeric_limits<double>::infinity());
    for (Vertex s : sources) d[s.idx] = 0;
    for (bool changed = true; changed;) {
      changed = false;
      for (Edge e : mesh.edges()) {
        if (!std::isfinite(lengths[e])) continue;
        const Halfedge h = SurfaceMesh::halfedge(e);
        const int a = mesh.tail(h).idx, b = mesh.tip(h).idx;
        for (auto [x, y] : {std::pair{a, b}, std::pair{b, a}})
          if (d[x] + lengths[e] < d[y] - 1e-12) {
            d[y] = d[x] + lengths[e];
            changed = true;
          }
      }
    }
    return d;
  };
  const std::vector<double> bf = bellman_ford(l);
  // An infinite and a NaN length are skipped, and do not spoil the rounding of the others (the
  // tie quantum is the finite lengths' mean): the distances are Bellman-Ford's without them.
  {
    EdgeData<double> broken = l;
    broken.raw()[7] = std::numeric_limits<double>::infinity();
    broken.raw()[40] = std::numeric_limits<double>::quiet_NaN();
    double finite_sum = 0;
    for (std::size_t e = 0; e < l.size(); ++e)
      if (e != 7 && e != 40) finite_sum += l.raw()[e];
    EXPECT_DOUBLE_EQ(tie_quantum(broken), 1e-11 * finite_sum / static_cast<double>(l.size() - 2));
    const std::vector<double> want = bellman_ford(broken);
    const ShortestPaths got = shortest_paths(mesh, broken, sources);
    for (Vertex v : mesh.vertices()) EXPECT_NEAR(got.dist[v.idx], want[v.idx], 1e-12) << v.idx;
  }
  const ShortestPaths sp = shortest_paths(mesh, l, sources);
  for (Vertex v : mesh.vertices()) {
    EXPECT_NEAR(sp.dist[v.idx], bf[v.idx], 1e-12) << v.idx;
    if (sp.via[v.idx] < 0) {
      EXPECT_EQ(sp.dist[v.idx], 0);
      continue;
    }
    const Halfedge h(sp.via[v.idx]);
    EXPECT_EQ(mesh.tip(h).idx, v.idx);
    EXPECT_NEAR(sp.dist[v.idx], sp.dist[mesh.tail(h).idx] + l[SurfaceMesh::edge(h)], 1e-12);
  }
  // Stopped at a vertex of median distance: it and every nearer vertex are final, and some
  // farther ones are not yet.
  std::vector<double> sorted = bf;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  const int mid = static_cast<int>(std::find(bf.begin(), bf.end(), median) - bf.begin());
  std::vector<char> stop(static_cast<std::size_t>(mesh.num_vertices()), 0);
  stop[static_cast<std::size_t>(mid)] = 1;
  const ShortestPaths early = shortest_paths(mesh, l, sources, stop);
  EXPECT_EQ(early.reached, mid);
  EXPECT_NEAR(early.dist[mid], bf[mid], 1e-12);
  int unfinished = 0;
  for (Vertex v : mesh.vertices()) {
    if (bf[v.idx] < bf[mid] - 1e-9) {
      EXPECT_NEAR(early.dist[v.idx], bf[v.idx], 1e-12) << v.idx;
    } else if (!(std::abs(early.dist[v.idx] - bf[v.idx]) < 1e-12)) {
      ++unfinished;
    }
  }
  EXPECT_GT(unfinished, mesh.num_vertices() / 4);
}

// With every length 1 nearly every distance is a tie: the tree, broken by vertex index, is the
// one a plain binary-heap Dijkstra with the same rule gives, edge for edge.
TEST(ShortestPaths, TiesBreakByVertexIndexAsABinaryHeapWould) {
  const TriangleMesh t = test::torus(12, 9);
  const SurfaceMesh mesh(t);
  const EdgeData<double> l(static_cast<std::size_t>(mesh.num_edges()), 1.0);
  const std::vector<Vertex> sources = {Vertex(0), Vertex(57)};
  std::vector<double> dist(static_cast<std::size_t>(mesh.num_vertices()),
                           std::numeric_limits<double>::infinity());
  std::vector<int> via(static_cast<std::size_t>(mesh.num_vertices()), -1);
  std::vector<char> settled(static_cast<std::size_t>(mesh.num_vertices()), 0);
  using Item = std::pair<long long, int>;  // keys of 1e-11 of the mean length, as the library's
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  auto key = [](double d) { return std::llround(d / 1e-11); };
  for (Vertex s : sources) {
    dist[s.idx] = 0;
    heap.emplace(0, s.idx);
  }
  while (!heap.empty()) {
    const int v = heap.top().second;
    heap.pop();
    if (settled[v]) continue;
    settled[v] = 1;
    mesh.for_each_outgoing(Vertex(v), [&](Halfedge h) {
      const int w = mesh.tip(h).idx;
      const double nd = dist[v] + 1.0;
      if (!settled[w] && (!std::isfinite(dist[w]) || key(nd) < key(dist[w]))) {
        dist[w] = nd;
        via[w] = h.idx;
        heap.emplace(key(nd), w);
      }
    });
  }
  const ShortestPaths sp = shortest_paths(mesh, l, sources);
  EXPECT_EQ(sp.dist, dist);
  EXPECT_EQ(sp.via, via);
}

}  // namespace
}  // namespace ricci
