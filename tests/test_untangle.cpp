// Repair of inverted faces in a straight planar drawing (layout/untangle.hpp): local convex
// combinations leave the valid part of the drawing where it is, the full solve embeds any drawing
// with a convex boundary (Tutte), and ear tips are reflected into their hole.
#include <gtest/gtest.h>

#include <random>

#include "fixtures.hpp"
#include "ricci/error.hpp"
#include "ricci/layout/untangle.hpp"

namespace ricci {
namespace {

std::vector<Vec2> planar(const TriangleMesh& t) {
  std::vector<Vec2> uv;
  for (const Vec3& p : t.positions) uv.emplace_back(p.x(), p.y());
  return uv;
}

std::vector<char> boundary_pinned(const SurfaceMesh& m) {
  std::vector<char> pinned(static_cast<std::size_t>(m.num_vertices()), 0);
  for (Vertex v : m.vertices()) pinned[v.idx] = m.is_boundary(v) ? 1 : 0;
  return pinned;
}

int count_flipped(const SurfaceMesh& m, const std::vector<Vec2>& uv) {
  int n = 0;
  for (Face f : m.faces()) {
    const auto v = m.face_vertices(f);
    const Vec2 a = uv[v[0].idx], b = uv[v[1].idx], c = uv[v[2].idx];
    if (!((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x() > 0)) ++n;
  }
  return n;
}

TEST(Untangle, ValidDrawingIsLeftAlone) {
  const TriangleMesh t = test::grid(6, 6);
  const SurfaceMesh m(t);
  std::vector<Vec2> uv = planar(t);
  const std::vector<Vec2> before = uv;
  const UntangleResult r = untangle(m, uv, boundary_pinned(m));
  EXPECT_EQ(r.flipped_before, 0);
  EXPECT_EQ(r.flipped_after, 0);
  EXPECT_EQ(r.moved_vertices, 0);
  for (std::size_t i = 0; i < uv.size(); ++i) EXPECT_EQ(uv[i], before[i]);
}

TEST(Untangle, OneDisplacedVertexIsRepairedLocally) {
  const int n = 16;
  const TriangleMesh t = test::grid(n, n);
  const SurfaceMesh m(t);
  std::vector<Vec2> uv = planar(t);
  const int moved = 8 * (n + 1) + 8;
  uv[moved] += Vec2(1.6 / n, 0.7 / n);  // past its right neighbour: its star folds over
  const std::vector<Vec2> before = uv;
  ASSERT_GT(count_flipped(m, uv), 0);
  const UntangleResult r = untangle(m, uv, boundary_pinned(m));
  EXPECT_GT(r.flipped_before, 0);
  EXPECT_EQ(r.flipped_after, 0);
  EXPECT_EQ(count_flipped(m, uv), 0);
  EXPECT_LT(r.moved_vertices, (n - 1) * (n - 1));  // a neighbourhood, not the whole grid
  // Vertices more than rings + 1 grid steps away from the displaced vertex have not moved.
  const int reach = r.rings + 1;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      if (std::abs(i - 8) > reach || std::abs(j - 8) > reach) {
        EXPECT_EQ(uv[j * (n + 1) + i], before[j * (n + 1) + i]) << i << "," << j;
      }
}

TEST(Untangle, ScrambledInteriorOfAConvexDrawingBecomesAnEmbedding) {
  // Tutte's theorem: positive weights and a strictly convex boundary give an embedding, however
  // tangled the start. The grid's boundary is made strictly convex by putting it on a circle.
  const int n = 10;
  const TriangleMesh t = test::grid(n, n);
  const SurfaceMesh m(t);
  std::vector<Vec2> uv = planar(t);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.1, 0.9);
  for (Vertex v : m.vertices()) {
    if (m.is_boundary(v)) {
      const Vec2 d = uv[v.idx] - Vec2(0.5, 0.5);
      uv[v.idx] = Vec2(0.5, 0.5) + d.normalized();
    } else {
      uv[v.idx] = Vec2(unit(rng), unit(rng));
    }
  }
  ASSERT_GT(count_flipped(m, uv), 10);
  const UntangleResult r = untangle(m, uv, boundary_pinned(m));
  EXPECT_EQ(r.flipped_after, 0);
  EXPECT_EQ(count_flipped(m, uv), 0);
}

TEST(Untangle, EarOnARoundHoleIsReflectedIntoTheHole) {
  // A square with a diamond-shaped hole a, c, d, e on the unit circle; the ear (a, c, b) has its
  // tip b on the circle between a and c, so drawn straight it folds over the face (a, S0, c).
  TriangleMesh t;
  t.positions = {{1, 0, 0},  {0, 1, 0},  {-1, 0, 0}, {0, -1, 0}, {2, 2, 0},
                 {-2, 2, 0}, {-2, -2, 0}, {2, -2, 0}, {std::sqrt(0.5), std::sqrt(0.5), 0}};
  const int a = 0, c = 1, d = 2, e = 3, s0 = 4, s1 = 5, s2 = 6, s3 = 7, b = 8;
  t.triangles = {{a, s0, c}, {c, s0, s1}, {c, s1, d}, {d, s1, s2}, {d, s2, e},
                 {e, s2, s3}, {e, s3, a}, {a, s3, s0}, {a, c, b}};
  const SurfaceMesh m(t);
  std::vector<Vec2> uv = planar(t);
  ASSERT_EQ(count_flipped(m, uv), 1);
  std::vector<char> pinned = boundary_pinned(m);
  // As the outer boundary (pinned = 1) the ear stays: its tip may not leave the outer circle.
  std::vector<Vec2> kept = uv;
  EXPECT_TRUE(untangle(m, kept, pinned).ear_tips.empty());
  for (int v : {a, c, d, e, b}) pinned[v] = 2;  // the diamond is a hole
  const UntangleResult r = untangle(m, uv, pinned);
  ASSERT_EQ(r.ear_tips, std::vector<int>{b});
  EXPECT_EQ(r.flipped_after, 0);
  EXPECT_EQ(r.moved_vertices, 0);
  EXPECT_NEAR(uv[b].x(), 1 - std::sqrt(0.5), 1e-15);  // the mirror image across x + y = 1
  EXPECT_NEAR(uv[b].y(), 1 - std::sqrt(0.5), 1e-15);
  for (int v = 0; v < 8; ++v) EXPECT_EQ(uv[v], planar(t)[v]);
}

TEST(Untangle, RefusesWrongSizes) {
  const TriangleMesh t = test::grid(2, 2);
  const SurfaceMesh m(t);
  std::vector<Vec2> uv(3);
  EXPECT_THROW(untangle(m, uv, boundary_pinned(m)), InvalidInput);
}

}  // namespace
}  // namespace ricci
