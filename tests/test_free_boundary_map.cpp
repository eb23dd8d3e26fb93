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

// A strip r in [1, 2] winding `turns` times about the z axis, rising slowly: a disk whose
// flattening is close to its projection, which overlaps itself once turns > 1.
TriangleMesh spiral_ramp(double turns, int steps) {
  TriangleMesh s;
  for (int j = 0; j <= steps; ++j) {
    const double t = 2 * pi * turns * j / steps;
    for (double r : {1.0, 1.5, 2.0})
      s.positions.emplace_back(r * std::cos(t), r * std::sin(t), 0.05 * t);
  }
  for (int j = 0; j < steps; ++j)
    for (int i = 0; i < 2; ++i) {
      const int a = 3 * j + i, b = 3 * j + i + 1, c = 3 * (j + 1) + i, d = 3 * (j + 1) + i + 1;
      s.triangles.push_back({a, b, d});
      s.triangles.push_back({a, d, c});
    }
  return s;
}

TEST(BoundarySelfCrossing, SimplePolygonsHaveNoneAndCrossingsAreFound) {
  std::vector<Vec2> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_FALSE(boundary_self_crossing(square));
  std::vector<Vec2> bowtie = {{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  const auto c = boundary_self_crossing(bowtie);
  ASSERT_TRUE(c);
  EXPECT_EQ((*c)[0], 0);
  EXPECT_EQ((*c)[1], 2);
  std::vector<Vec2> round;
  for (int k = 0; k < 2000; ++k)
    round.emplace_back(std::cos(2 * pi * k / 2000), std::sin(2 * pi * k / 2000));
  EXPECT_FALSE(boundary_self_crossing(round));
  // One vertex pulled across the far side: edges 999-1000 and 1000-1001 cross the circle's
  // edges near angle pi + ... ; some pair must be found, and it is not an adjacent one.
  std::vector<Vec2> dent = round;
  dent[1000] = Vec2(1.5, 0.01);
  const auto d = boundary_self_crossing(dent);
  ASSERT_TRUE(d);
  EXPECT_TRUE((*d)[0] == 999 || (*d)[0] == 1000 || (*d)[1] == 999 || (*d)[1] == 1000)
      << (*d)[0] << " " << (*d)[1];
  // A vertex touching a non-adjacent edge counts as a crossing.
  std::vector<Vec2> touch = {{0, 0}, {2, 0}, {2, 2}, {1, 0}, {0, 2}};
  EXPECT_TRUE(boundary_self_crossing(touch));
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
  const TriangleMesh s = spiral_ramp(1.5, 150);
  const SurfaceMesh mesh(s);
  const FreeBoundaryMap map = map_free_boundary(mesh, s.positions);
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  EXPECT_EQ(map.distortion.flipped_faces, 0);  // locally injective...
  ASSERT_TRUE(map.overlap);                    // ...but not one sheet
  for (int v : *map.overlap) EXPECT_TRUE(mesh.is_boundary(Vertex(v))) << v;
  // Less than one turn: no overlap.
  const TriangleMesh t = spiral_ramp(0.8, 80);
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
