// The free-boundary flattening (maps/free_boundary_map.hpp): isometric on flat disks, the
// stereographic projection on a round hemisphere (closed form), similarity-equivariant, and the
// boundary crossing test that certifies (or refutes) global injectivity.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "fixtures.hpp"
#include "ricci/error.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/maps/free_boundary_map.hpp"

namespace ricci {
namespace {

constexpr double pi = std::numbers::pi;

// The unit hemisphere z >= 0: the pole, then `rings` rings of `m` vertices at polar angles
// theta_k = (pi / 2) k / rings, the last one the equator.
TriangleMesh hemisphere(int rings, int m) {
  TriangleMesh h;
  h.positions.emplace_back(0, 0, 1);
  for (int k = 1; k <= rings; ++k) {
    const double t = pi / 2 * k / rings;
    for (int i = 0; i < m; ++i) {
      const double p = 2 * pi * (i + 0.5 * (k % 2)) / m;
      h.positions.emplace_back(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t));
    }
  }
  auto id = [m](int k, int i) { return 1 + (k - 1) * m + (i + m) % m; };
  for (int i = 0; i < m; ++i) h.triangles.push_back({0, id(1, i), id(1, i + 1)});
  for (int k = 1; k < rings; ++k)
    for (int i = 0; i < m; ++i) {
      // Ring k + 1 is shifted by half a step against ring k when k is even, back when odd.
      const int s = k % 2 ? 1 : 0;
      h.triangles.push_back({id(k, i), id(k + 1, i - 1 + s), id(k + 1, i + s)});
      h.triangles.push_back({id(k, i), id(k + 1, i + s), id(k, i + 1)});
    }
  return h;
}

// Do segments a-b and c-d meet? (independent of the library's predicate: by parameters)
bool meet(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const Vec2 r = b - a, q = d - c;
  const double den = r.x() * q.y() - r.y() * q.x();
  if (den == 0) return false;  // the tests' polygons have no collinear overlaps
  const Vec2 w = c - a;
  const double t = (w.x() * q.y() - w.y() * q.x()) / den, u = (w.x() * r.y() - w.y() * r.x()) / den;
  return t >= -1e-12 && t <= 1 + 1e-12 && u >= -1e-12 && u <= 1 + 1e-12;
}

void expect_real_crossing(const std::vector<Vec2>& p, const SelfCrossing& c) {
  ASSERT_TRUE(c.checked);
  ASSERT_TRUE(c.edges);
  const int n = static_cast<int>(p.size()), e = (*c.edges)[0], f = (*c.edges)[1];
  EXPECT_LT(e, f);
  EXPECT_FALSE(f == e + 1 || (e == 0 && f == n - 1)) << "adjacent edges " << e << " " << f;
  EXPECT_TRUE(meet(p[e], p[(e + 1) % n], p[f], p[(f + 1) % n])) << e << " " << f;
}

TEST(BoundarySelfCrossing, SimplePolygonsHaveNoneAndCrossingsAreFound) {
  std::vector<Vec2> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_TRUE(boundary_self_crossing(square).checked);
  EXPECT_FALSE(boundary_self_crossing(square).edges);
  std::vector<Vec2> bowtie = {{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  const SelfCrossing c = boundary_self_crossing(bowtie);
  expect_real_crossing(bowtie, c);
  EXPECT_EQ((*c.edges)[0], 0);
  EXPECT_EQ((*c.edges)[1], 2);
  std::vector<Vec2> round;
  for (int k = 0; k < 2000; ++k)
    round.emplace_back(std::cos(2 * pi * k / 2000), std::sin(2 * pi * k / 2000));
  EXPECT_FALSE(boundary_self_crossing(round).edges);
  // One vertex (at angle pi) pulled across to (1.5, 0.01): its two edges cross the circle's
  // edges near angle 0.
  std::vector<Vec2> dent = round;
  dent[1000] = Vec2(1.5, 0.01);
  const SelfCrossing d = boundary_self_crossing(dent);
  expect_real_crossing(dent, d);
  EXPECT_TRUE((*d.edges)[1] == 999 || (*d.edges)[1] == 1000) << (*d.edges)[1];
  // A vertex touching a non-adjacent edge counts as a crossing.
  std::vector<Vec2> touch = {{0, 0}, {2, 0}, {2, 2}, {1, 0}, {0, 2}};
  EXPECT_TRUE(boundary_self_crossing(touch).edges);
  std::vector<Vec2> bad = square;
  bad[2].x() = std::nan("");
  EXPECT_THROW(boundary_self_crossing(bad), InvalidInput);
}

TEST(BoundarySelfCrossing, LongEdgesAndMixedScalesStayCheap) {
  // A gear: 4000 vertices alternating between radius 0.1 and 1, every edge long against the
  // spacing of the others. Bucketing by bounding boxes was quadratic here.
  std::vector<Vec2> gear;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const double r = k % 2 ? 1.0 : 0.1, t = 2 * pi * k / n;
    gear.emplace_back(r * std::cos(t), r * std::sin(t));
  }
  const SelfCrossing g = boundary_self_crossing(gear, 50'000'000);
  EXPECT_TRUE(g.checked);
  EXPECT_FALSE(g.edges);
  // Six orders of magnitude: 5000 vertices on a unit arc and one a million units away.
  std::vector<Vec2> far;
  for (int k = 0; k < 5000; ++k) far.emplace_back(std::cos(pi * k / 4999), std::sin(pi * k / 4999));
  far.emplace_back(0.0, -1e6);
  const SelfCrossing f = boundary_self_crossing(far, 50'000'000);
  EXPECT_TRUE(f.checked);
  EXPECT_FALSE(f.edges);
  far.back() = Vec2(0.0, 0.5);  // now inside the arc: the closing edges cross nothing...
  EXPECT_FALSE(boundary_self_crossing(far).edges);
  far.back() = Vec2(0.0, 1.5);  // ...above it they cross the arc
  expect_real_crossing(far, boundary_self_crossing(far));
  // Out of work: no answer rather than a long wait (a gear of 40000 teeth needs about 1e9 steps
  // to separate its edges near the hub).
  std::vector<Vec2> big;
  for (int k = 0; k < 40000; ++k) {
    const double r = k % 2 ? 1.0 : 0.1, t = 2 * pi * k / 40000;
    big.emplace_back(r * std::cos(t), r * std::sin(t));
  }
  const SelfCrossing tired = boundary_self_crossing(big, 10'000'000);
  EXPECT_FALSE(tired.checked);
  EXPECT_FALSE(tired.edges);
}

TEST(FreeBoundaryMap, PlanarDiskIsReproducedIsometrically) {
  TriangleMesh g = test::grid(12, 7, 3.0, 1.75);
  // A rigid motion in space: the flattening must undo it.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  for (Vec3& p : g.positions) p = R * p + Vec3(4, -1, 2);
  const SurfaceMesh m(g);
  const FreeBoundaryMap map = map_free_boundary(m, g.positions);
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  EXPECT_FALSE(map.overlap);
  EXPECT_NEAR(map.area, 3.0 * 1.75, 1e-9);
  EXPECT_NEAR(map.boundary_length, 2 * (3.0 + 1.75), 1e-9);
  const EdgeData<double> l = edge_lengths(m, g.positions);
  for (Edge e : m.edges()) {
    const Halfedge h = SurfaceMesh::halfedge(e);
    EXPECT_NEAR((map.vertex_uv[m.tip(h).idx] - map.vertex_uv[m.tail(h).idx]).norm(), l[e], 1e-9);
  }
  EXPECT_NEAR(map.distortion.qc_max, 1.0, 1e-9);
  EXPECT_EQ(map.distortion.flipped_faces, 0);
}

TEST(FreeBoundaryMap, HemisphereGoesToTheUnitDiskByStereographicProjection) {
  // Inverse stereographic projection w -> S^2 has metric 4|dw|^2 / (1 + |w|^2)^2: scale 1 on the
  // unit circle, so the flat metric with u = 0 on the equator is the unit disk's, and the ring at
  // polar angle theta goes to the circle of radius tan(theta / 2) about the pole's image.
  const int rings = 16, m = 64;
  const TriangleMesh h = hemisphere(rings, m);
  const SurfaceMesh mesh(h);
  const FreeBoundaryMap map = map_free_boundary(mesh, h.positions);
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  EXPECT_FALSE(map.overlap);
  EXPECT_EQ(map.distortion.flipped_faces, 0);
  EXPECT_LT(map.max_curvature_error, 1e-10);
  // The discrete equator is the inscribed 64-gon: its length is 2 m sin(pi / m).
  EXPECT_NEAR(map.boundary_length, 2 * m * std::sin(pi / m), 1e-8);
  EXPECT_NEAR(map.area, pi, 0.01 * pi);
  const Vec2 pole = map.vertex_uv[0];
  EXPECT_LT(pole.norm(), 1e-9);  // symmetric: the pole is the area centroid
  for (int k = 1; k <= rings; ++k) {
    const double expected = std::tan(pi / 4 * k / rings);
    for (int i = 0; i < m; ++i)
      ASSERT_NEAR((map.vertex_uv[1 + (k - 1) * m + i] - pole).norm(), expected, 0.01 * expected)
          << "ring " << k << " vertex " << i;
  }
}

TEST(FreeBoundaryMap, EquivariantUnderScaling) {
  const TriangleMesh h = hemisphere(8, 32);
  TriangleMesh big = h;
  for (Vec3& p : big.positions) p *= 3.0;
  const SurfaceMesh mesh(h);
  const FreeBoundaryMap a = map_free_boundary(mesh, h.positions);
  const FreeBoundaryMap b = map_free_boundary(mesh, big.positions);
  ASSERT_EQ(a.status, FlowStatus::converged);
  ASSERT_EQ(b.status, FlowStatus::converged);
  EXPECT_NEAR(b.area, 9 * a.area, 1e-9 * b.area);
  for (Vertex v : mesh.vertices())
    EXPECT_LT((b.vertex_uv[v.idx] - 3.0 * a.vertex_uv[v.idx]).norm(), 1e-8);
  EXPECT_NEAR(a.distortion.qc_mean, b.distortion.qc_mean, 1e-9);
}

TEST(FreeBoundaryMap, OverlappingImageIsReportedWithTheCrossingEdges) {
  const TriangleMesh s = test::spiral_ramp(1.5, 150);
  const SurfaceMesh mesh(s);
  const FreeBoundaryMap map = map_free_boundary(mesh, s.positions);
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  EXPECT_EQ(map.distortion.flipped_faces, 0);  // locally injective...
  ASSERT_TRUE(map.overlap);                    // ...but not one sheet
  // The two reported edges are edges of the boundary loop and cross in the image.
  const auto& q = *map.overlap;
  const std::vector<Vertex> loop = mesh.boundary_loops()[0].vertices;
  auto on_loop = [&](int a, int b) {
    for (std::size_t k = 0; k < loop.size(); ++k)
      if (loop[k].idx == a && loop[(k + 1) % loop.size()].idx == b) return true;
    return false;
  };
  EXPECT_TRUE(on_loop(q[0], q[1]));
  EXPECT_TRUE(on_loop(q[2], q[3]));
  EXPECT_TRUE(
      meet(map.vertex_uv[q[0]], map.vertex_uv[q[1]], map.vertex_uv[q[2]], map.vertex_uv[q[3]]));
  // Less than one turn: no overlap.
  const TriangleMesh t = test::spiral_ramp(0.8, 80);
  const SurfaceMesh one(t);
  const FreeBoundaryMap ok = map_free_boundary(one, t.positions);
  ASSERT_EQ(ok.status, FlowStatus::converged);
  EXPECT_FALSE(ok.overlap);
}

TEST(FreeBoundaryMap, RefusesSurfacesThatAreNotDisks) {
  const TriangleMesh t = test::torus(8, 6);
  const SurfaceMesh mesh(t);
  EXPECT_THROW(map_free_boundary(mesh, t.positions), TopologyError);
}

}  // namespace
}  // namespace ricci
