// Input edges followed through intrinsic flips (topology/flip_tracking.hpp) and the harmonic
// unfolding that uses them (layout/harmonic_untangle.hpp).
#include <gtest/gtest.h>

#include <random>

#include "fixtures.hpp"
#include "ricci/topology/flip_tracking.hpp"

namespace ricci {
namespace {

// Random flips that SurfaceMesh::flip accepts and whose quads have four distinct sides.
std::vector<int> random_flips(const SurfaceMesh& mesh, int count, unsigned seed) {
  SurfaceMesh cur = mesh;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pick(0, mesh.num_edges() - 1);
  std::vector<int> flips;
  for (int tries = 0; static_cast<int>(flips.size()) < count && tries < 100 * count; ++tries) {
    const Edge e(pick(rng));
    const Halfedge h = SurfaceMesh::halfedge(e), t = SurfaceMesh::twin(h);
    const Halfedge a1 = cur.next(h), a2 = cur.next(a1), b1 = cur.next(t), b2 = cur.next(b1);
    const Edge s[4] = {SurfaceMesh::edge(a1), SurfaceMesh::edge(a2), SurfaceMesh::edge(b1),
                       SurfaceMesh::edge(b2)};
    bool distinct = cur.face(h) != cur.face(t) && cur.tail(h) != cur.tail(t);
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) distinct = distinct && s[i] != s[j];
    if (!distinct || !cur.flip(e)) continue;
    flips.push_back(e.idx);
  }
  return flips;
}

TEST(FlipTracking, WithoutFlipsEveryEdgeRunsAlongItself) {
  const SurfaceMesh mesh(test::torus(8, 6));
  const auto paths = track_edges(mesh, {});
  ASSERT_TRUE(paths.has_value());
  for (Edge e : mesh.edges()) {
    const TrackedEdge& p = (*paths)[static_cast<std::size_t>(e.idx)];
    EXPECT_TRUE(p.crossings.empty());
    EXPECT_EQ(p.along, SurfaceMesh::halfedge(e));
  }
}

TEST(FlipTracking, FlippedEdgeCrossesTheNewOne) {
  const SurfaceMesh mesh(test::torus(8, 6));
  const Edge e(5);
  SurfaceMesh flipped;
  const auto paths = track_edges(mesh, {e.idx}, &flipped);
  ASSERT_TRUE(paths.has_value());
  const TrackedEdge& p = (*paths)[5];
  ASSERT_EQ(p.crossings.size(), 1u);
  EXPECT_EQ(SurfaceMesh::edge(p.crossings[0]), e);  // the new diagonal has the same index
  EXPECT_EQ(flipped.tail(p.start), p.from);
  EXPECT_EQ(flipped.tail(p.end), p.to);
  // Every other edge is still an edge.
  for (Edge x : mesh.edges())
    if (x != e) {
      EXPECT_TRUE((*paths)[static_cast<std::size_t>(x.idx)].crossings.empty()) << x.idx;
    }
}

// Flipping back in reverse order undoes the surgery: every input edge runs along an edge again,
// from its tail to its tip, after paths that crossed many edges on the way.
TEST(FlipTracking, FlipsUndoneInReverseGiveTheEdgesBack) {
  const SurfaceMesh mesh(test::torus(10, 8));
  for (unsigned seed : {1u, 2u, 3u}) {
    std::vector<int> flips = random_flips(mesh, 400, seed);
    ASSERT_GT(flips.size(), 300u);
    SurfaceMesh direct = mesh;
    for (int e : flips) ASSERT_TRUE(direct.flip(Edge(e)));
    SurfaceMesh tracked_mesh;
    const auto forward = track_edges(mesh, flips, &tracked_mesh);
    ASSERT_TRUE(forward.has_value());
    std::size_t crossings = 0;
    for (const TrackedEdge& p : *forward) crossings += p.crossings.size();
    EXPECT_GT(crossings, 100u);  // the edges do wander
    for (Face f : direct.faces()) EXPECT_EQ(direct.face_vertices(f), tracked_mesh.face_vertices(f));
    std::vector<int> both = flips;
    both.insert(both.end(), flips.rbegin(), flips.rend());
    SurfaceMesh back;
    const auto round_trip = track_edges(mesh, both, &back);
    ASSERT_TRUE(round_trip.has_value());
    for (Edge e : mesh.edges()) {
      const TrackedEdge& p = (*round_trip)[static_cast<std::size_t>(e.idx)];
      EXPECT_TRUE(p.crossings.empty()) << "edge " << e.idx;
      ASSERT_TRUE(p.along.valid());
      EXPECT_EQ(SurfaceMesh::edge(p.along), e);  // the very edge, not a parallel one
      EXPECT_EQ(back.tail(p.along), mesh.tail(SurfaceMesh::halfedge(e)));
      EXPECT_EQ(back.tip(p.along), mesh.tip(SurfaceMesh::halfedge(e)));
    }
  }
}

TEST(FlipTracking, RefusesAnEdgeThatIsNoEdge) {
  const SurfaceMesh mesh(test::torus(8, 6));
  EXPECT_FALSE(track_edges(mesh, {mesh.num_edges()}).has_value());
  EXPECT_FALSE(track_edges(mesh, {-1}).has_value());
}

}  // namespace
}  // namespace ricci
