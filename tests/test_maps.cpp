// Conformal maps of disks: rectangles with closed-form moduli, the unit disk onto itself, round
// boundaries, zero flipped faces on real disks, invariance under rigid motion and scale.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <cmath>
#include <complex>
#include <numbers>
#include <optional>
#include <string>

#include "fixtures.hpp"
#include "ricci/error.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/layout/flat_layout.hpp"
#include "ricci/layout/hyperbolic_layout.hpp"
#include "ricci/maps/disk_map.hpp"
#include "ricci/mesh/io.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

constexpr double pi = std::numbers::pi;

// Polar disk: rings of vertices on circles of radius k / rings, exactly on the unit circle last.
TriangleMesh polar_disk(int rings, int sectors) {
  TriangleMesh m;
  m.positions.emplace_back(0, 0, 0);
  for (int r = 1; r <= rings; ++r)
    for (int s = 0; s < sectors * r; ++s) {
      const double t = 2 * pi * s / (sectors * r);
      m.positions.emplace_back(std::cos(t) * r / rings, std::sin(t) * r / rings, 0.0);
    }
  auto ring_start = [&](int r) { return r == 0 ? 0 : 1 + sectors * (r - 1) * r / 2; };
  auto id = [&](int r, int s) { return r == 0 ? 0 : ring_start(r) + (s % (sectors * r)); };
  for (int s = 0; s < sectors; ++s) m.triangles.push_back({0, id(1, s), id(1, s + 1)});
  for (int r = 1; r < rings; ++r) {
    // Ring r has sectors*r vertices, ring r+1 has sectors*(r+1): walk both by angle.
    const int n0 = sectors * r, n1 = sectors * (r + 1);
    int i = 0, j = 0;
    while (i < n0 || j < n1) {
      const double ti = (i + 1.0) / n0, tj = (j + 1.0) / n1;
      if (j < n1 && (i >= n0 || tj <= ti)) {
        m.triangles.push_back({id(r, i), id(r + 1, j), id(r + 1, j + 1)});
        ++j;
      } else {
        m.triangles.push_back({id(r, i), id(r + 1, j), id(r, i + 1)});
        ++i;
      }
    }
  }
  return m;
}

TEST(Layout, FlatDiskIsReproducedUpToRigidMotion) {
  const TriangleMesh g = test::grid(6, 4, 2.0, 1.0);
  const SurfaceMesh m(g);
  const FlatLayout lay = layout_flat(m, edge_lengths(m, g.positions));
  EXPECT_LT(lay.max_mismatch, 1e-14);
  // All pairwise distances agree with the input's.
  for (int a = 0; a < m.num_vertices(); a += 3)
    for (int b = 0; b < m.num_vertices(); b += 5) {
      const double d_in = (g.positions[a] - g.positions[b]).norm();
      EXPECT_NEAR((lay.vertex[Vertex(a)] - lay.vertex[Vertex(b)]).norm(), d_in, 1e-13);
    }
}

// The development (layout/develop.hpp) computes each face's local corner in parallel and places
// the faces in traversal order: on one thread and on all, the same bits; every face placed with
// its own side lengths (flat: |p - q| = l; in the Poincare disk, the hyperbolic distance); and of
// several faces that are no triangles, the error names the first in traversal order (here the
// root face, the last face with a boundary side), not the least index.
TEST(Layout, DevelopmentIsTheSameOnAnyThreadCountAndKeepsEveryLength) {
  const TriangleMesh g = polar_disk(40, 6);
  const SurfaceMesh m(g);
  ASSERT_GT(m.num_faces(), 4 * 2048);  // several blocks of the parallel pass
  const EdgeData<double> flat = edge_lengths(m, g.positions);
  EdgeData<double> hyp = flat;
  for (double& l : hyp.raw()) l *= 0.5;
  FlatLayout f1;
  HyperbolicLayout h1;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    f1 = layout_flat(m, flat);
    h1 = layout_hyperbolic(m, hyp, EdgeData<char>(), Halfedge());
  }
  const FlatLayout f = layout_flat(m, flat);
  const HyperbolicLayout h = layout_hyperbolic(m, hyp, EdgeData<char>(), Halfedge());
  for (Corner c : m.corners()) {
    ASSERT_EQ(f.corner[c], f1.corner[c]) << c.idx;
    ASSERT_EQ(h.corner[c], h1.corner[c]) << c.idx;
  }
  EXPECT_EQ(f.max_mismatch, f1.max_mismatch);
  EXPECT_EQ(h.max_mismatch, h1.max_mismatch);
  EXPECT_LT(f.max_mismatch, 1e-13);  // (the flat lengths are no closed hyperbolic metric)
  double flat_error = 0, hyperbolic_error = 0;
  for (Halfedge e : m.halfedges()) {
    if (m.is_boundary(e)) continue;
    const Vec2 p = f.corner[m.corner(e)], q = f.corner[m.corner(m.next(e))];
    flat_error = std::max(flat_error, std::abs((p - q).norm() - flat[SurfaceMesh::edge(e)]) /
                                          flat[SurfaceMesh::edge(e)]);
    const Vec2 a = h.corner[m.corner(e)], b = h.corner[m.corner(m.next(e))];
    const double d = hyperbolic_distance({a.x(), a.y()}, {b.x(), b.y()});
    hyperbolic_error =
        std::max(hyperbolic_error, std::abs(d - hyp[SurfaceMesh::edge(e)]) / hyp[SurfaceMesh::edge(e)]);
  }
  EXPECT_LT(flat_error, 1e-11);
  EXPECT_LT(hyperbolic_error, 1e-11);
  // Two bad places: a spoke of the centre (faces of low index) and the boundary side of the last
  // face with one, which is the root.
  int root = -1;
  Halfedge rim;
  for (int fi = m.num_faces() - 1; fi >= 0 && root < 0; --fi) {
    Halfedge x = m.halfedge(Face(fi));
    for (int k = 0; k < 3; ++k, x = m.next(x))
      if (m.is_boundary(SurfaceMesh::twin(x))) {
        root = fi;
        rim = x;
      }
  }
  ASSERT_GT(root, m.num_faces() / 2);
  EdgeData<double> bad = hyp;
  bad[SurfaceMesh::edge(rim)] = 100;
  bad[SurfaceMesh::edge(m.halfedge(Face(0)))] = 100;
  const std::string expected = "face " + std::to_string(root) + " is no hyperbolic triangle";
  for (int threads : {1, 0}) {
    std::optional<tbb::global_control> limit;
    if (threads == 1) limit.emplace(tbb::global_control::max_allowed_parallelism, 1);
    try {
      layout_hyperbolic(m, bad, EdgeData<char>(), m.halfedge(Face(root)));
      ADD_FAILURE() << "no error";
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
}

TEST(RectangleMap, PlanarRectangleHasItsAspectRatioAsModulus) {
  for (int n : {4, 16}) {
    const TriangleMesh g = test::grid(2 * n, n, 2.0, 1.0);
    const SurfaceMesh m(g);
    const int a = 0, b = 2 * n, c = (2 * n + 1) * (n + 1) - 1, d = (2 * n + 1) * n;
    const ConformalMap map = map_to_rectangle(m, g.positions, {a, b, c, d});
    ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
    ASSERT_TRUE(map.modulus);
    EXPECT_NEAR(*map.modulus, 0.5, 1e-9);
    for (Vertex v : m.vertices())
      EXPECT_NEAR(
          (map.vertex_uv[v.idx] - Vec2(g.positions[v.idx].x(), g.positions[v.idx].y()) / 2).norm(),
          0, 1e-9);
    EXPECT_EQ(map.distortion.flipped_faces, 0);
    EXPECT_NEAR(map.distortion.qc_max, 1, 1e-9);
  }
}

TEST(RectangleMap, RefusesCornersOutOfOrderOrInside) {
  const TriangleMesh g = test::grid(4, 4);
  const SurfaceMesh m(g);
  EXPECT_THROW(map_to_rectangle(m, g.positions, {0, 24, 4, 20}), InvalidInput);  // not ccw
  EXPECT_THROW(map_to_rectangle(m, g.positions, {0, 4, 12, 20}), InvalidInput);  // 12 inside
  EXPECT_THROW(
      map_to_rectangle(SurfaceMesh(test::torus(5, 5)), test::torus(5, 5).positions, {0, 1, 2, 3}),
      TopologyError);
}

TEST(RectangleMap, ModulusInvariantUnderRigidMotionAndScale) {
  const TriangleMesh h = read_mesh(test::data_dir() / "hemisphere.obj").mesh;
  const SurfaceMesh m(h);
  const auto loop = m.boundary_loops()[0].vertices;
  const std::size_t n = loop.size();
  const std::array<int, 4> corners = {loop[0].idx, loop[n / 4].idx, loop[n / 2].idx,
                                      loop[3 * n / 4].idx};
  TriangleMesh moved = h;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -1, 2).normalized()).matrix();
  for (Vec3& p : moved.positions) p = 7.25 * (R * p) + Vec3(-3, 5, 1);
  const ConformalMap m1 = map_to_rectangle(m, h.positions, corners);
  const ConformalMap m2 = map_to_rectangle(m, moved.positions, corners);
  ASSERT_EQ(m1.status, FlowStatus::converged) << m1.message;
  ASSERT_EQ(m2.status, FlowStatus::converged) << m2.message;
  // Four symmetric corners on a hemisphere's equator: a square, modulus 1 up to discretization.
  EXPECT_NEAR(*m1.modulus, 1.0, 1e-2);
  EXPECT_NEAR(*m2.modulus / *m1.modulus, 1.0, 1e-9);
  EXPECT_EQ(m1.distortion.flipped_faces, 0);
}

// Largest distance between the disk map of the polar unit disk and the identity up to rotation.
double unit_disk_error(int rings, DiskMethod method) {
  const TriangleMesh d = polar_disk(rings, 6);
  const SurfaceMesh m(d);
  DiskMapOptions opt;
  opt.method = method;
  opt.center = 0;
  opt.boundary_vertex = m.boundary_loops()[0].vertices[0].idx;
  const ConformalMap map = map_to_disk(m, d.positions, opt);
  EXPECT_EQ(map.status, FlowStatus::converged) << map.message;
  EXPECT_EQ(map.distortion.flipped_faces, 0);
  const Vec2 w = map.vertex_uv[opt.boundary_vertex];
  const Vec2 p(d.positions[opt.boundary_vertex].x(), d.positions[opt.boundary_vertex].y());
  const double rot = std::atan2(w.y(), w.x()) - std::atan2(p.y(), p.x());
  double worst = 0;
  for (Vertex v : m.vertices()) {
    const Vec2 q(d.positions[v.idx].x(), d.positions[v.idx].y());
    const Vec2 expect(std::cos(rot) * q.x() - std::sin(rot) * q.y(),
                      std::sin(rot) * q.x() + std::cos(rot) * q.y());
    worst = std::max(worst, (map.vertex_uv[v.idx] - expect).norm());
  }
  return worst;
}

TEST(DiskMap, UnitDiskMapsToItselfUpToRotation) {
  // Inscribed polygon: the polar disk's own metric already has its boundary inscribed in the
  // circle and is flat, so the map is the identity up to rounding.
  for (int rings : {4, 8}) EXPECT_LT(unit_disk_error(rings, DiskMethod::inscribed_polygon), 1e-9);
  // Punctured annulus: the centre's link is a polygon, not a circle, so the map is the identity
  // only in the limit; the error shrinks with the mesh size.
  const double coarse = unit_disk_error(4, DiskMethod::punctured_annulus);
  const double fine = unit_disk_error(8, DiskMethod::punctured_annulus);
  EXPECT_LT(coarse, 0.03);
  EXPECT_LT(fine, 0.6 * coarse);
}

TEST(DiskMap, ADiskWithoutInteriorVerticesMapsOntoItsCircle) {
  // A convex polygon triangulated as a fan: every vertex is on the boundary, so no vertex can go
  // to 0 (found by fuzz_map: the default centre was -1). A polygon inscribed in a circle is
  // already a flat metric of the kind wanted; the image is one of its Mobius images in the unit
  // disk (no centre fixes which), so the length cross ratios of the interior edges are kept.
  TriangleMesh fan;
  const int n = 7;
  for (int k = 0; k < n; ++k) {
    const double t = 2 * pi * (k + 0.3 * std::sin(k)) / n;  // irregular, still convex
    fan.positions.emplace_back(2 * std::cos(t) + 1, 2 * std::sin(t), 0.5);
  }
  for (int k = 1; k + 1 < n; ++k) fan.triangles.push_back({0, k, k + 1});
  const SurfaceMesh m(fan);
  const ConformalMap map = map_to_disk(m, fan.positions);
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  for (const Vec2& z : map.vertex_uv) EXPECT_NEAR(z.norm(), 1.0, 1e-9);
  EXPECT_EQ(map.distortion.flipped_faces, 0);
  // Edge 0-k between the faces (0, k-1, k) and (0, k, k+1): lcr = l(0,k+1) l(k,k-1) / l(k+1,k)
  // l(k-1,0).
  for (int k = 2; k + 1 < n; ++k) {
    auto lcr = [&](auto d) { return d(0, k + 1) * d(k, k - 1) / (d(k + 1, k) * d(k - 1, 0)); };
    const double before =
        lcr([&](int a, int b) { return (fan.positions[a] - fan.positions[b]).norm(); });
    const double after =
        lcr([&](int a, int b) { return (map.vertex_uv[a] - map.vertex_uv[b]).norm(); });
    EXPECT_NEAR(after, before, 1e-9 * before) << "edge 0-" << k;
  }
  DiskMapOptions o;
  auto refusal = [&] {
    try {
      map_to_disk(m, fan.positions, o);
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  o.center = 0;  // a boundary vertex: refused, naming it
  EXPECT_NE(refusal().find("vertex 0 is not"), std::string::npos) << refusal();
  o.center = -5;  // not "the default" (-1), not a vertex: the message names -5
  EXPECT_NE(refusal().find("not -5"), std::string::npos) << refusal();
}

TEST(DiskMap, TheTwoMethodsAgree) {
  // Two discretizations of one Riemann map (same centre and boundary vertex): they differ by the
  // treatment of the centre's star only, an O(h) effect that fades away from the centre.
  const TriangleMesh h = read_mesh(test::data_dir() / "hemisphere.obj").mesh;
  const SurfaceMesh m(h);
  DiskMapOptions opt;
  opt.method = DiskMethod::inscribed_polygon;
  const ConformalMap a = map_to_disk(m, h.positions, opt);
  opt.method = DiskMethod::punctured_annulus;
  const ConformalMap b = map_to_disk(m, h.positions, opt);
  ASSERT_EQ(a.status, FlowStatus::converged) << a.message;
  ASSERT_EQ(b.status, FlowStatus::converged) << b.message;
  double worst = 0;
  for (Vertex v : m.vertices()) worst = std::max(worst, (a.vertex_uv[v.idx] - b.vertex_uv[v.idx]).norm());
  EXPECT_LT(worst, 5e-3);
  EXPECT_NEAR(a.distortion.qc_mean, b.distortion.qc_mean, 1e-3);
  EXPECT_LT(b.newton_iterations, a.newton_iterations);  // one flow instead of several
}

// With the centre chosen (the vertex farthest from the boundary), the punctured disk map cuts its
// annulus along the centre's shortest path to the boundary; with that centre given, it searches a
// shortest path in the flat metric instead. The cut only decides where the layout starts: the
// two maps agree to rounding.
TEST(DiskMap, TheCutFromTheCentresPathGivesTheSameMap) {
  for (const char* file : {"hemisphere.obj", "cat_head.obj"}) {
    SCOPED_TRACE(file);
    const TriangleMesh h = read_mesh(test::data_dir() / file).mesh;
    const SurfaceMesh m(h);
    const ConformalMap chosen = map_to_disk(m, h.positions);
    ASSERT_EQ(chosen.status, FlowStatus::converged) << chosen.message;
    int center = -1;
    for (Vertex v : m.vertices())
      if (chosen.vertex_uv[v.idx] == Vec2::Zero()) center = v.idx;
    ASSERT_GE(center, 0);
    DiskMapOptions given;
    given.center = center;
    const ConformalMap searched = map_to_disk(m, h.positions, given);
    ASSERT_EQ(searched.status, FlowStatus::converged) << searched.message;
    double worst = 0, gap = 0;
    for (Vertex v : m.vertices()) {
      worst = std::max(worst, (chosen.vertex_uv[v.idx] - searched.vertex_uv[v.idx]).norm());
      gap = std::max(gap, std::abs(chosen.vertex_uv[v.idx].x() - searched.vertex_uv[v.idx].x()));
    }
    EXPECT_LT(worst, 1e-11);
    EXPECT_GT(gap, 0.0) << "the same bits: the two cuts were the same path";
  }
}

TEST(DiskMap, BoundaryOnTheUnitCircleAndNormalization) {
  const TriangleMesh h = read_mesh(test::data_dir() / "cat_head.obj").mesh;
  const SurfaceMesh m(h);
  DiskMapOptions opt;
  const ConformalMap map = map_to_disk(m, h.positions, opt);
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  const std::vector<BoundaryLoop> loops = m.boundary_loops();
  for (Vertex v : loops[0].vertices) EXPECT_NEAR(map.vertex_uv[v.idx].norm(), 1, 1e-8);
  const Vertex first = m.boundary_loops()[0].vertices[0];
  EXPECT_NEAR((map.vertex_uv[first.idx] - Vec2(1, 0)).norm(), 0, 1e-8);
  EXPECT_EQ(map.distortion.flipped_faces, 0);
  for (Vertex v : m.vertices()) EXPECT_LE(map.vertex_uv[v.idx].norm(), 1 + 1e-8);
}

TEST(DiskMapShared, RealDisksMapWithoutFlippedFaces) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  struct Case {
    const char* file;
    double qc_mean_at_most;
  };
  for (const Case& c :
       {Case{"hemisphere.obj", 1.03}, Case{"face.obj", 1.05}, Case{"cat_head.obj", 1.5}}) {
    SCOPED_TRACE(c.file);
    const TriangleMesh t = read_mesh(dir / c.file).mesh;
    const SurfaceMesh m(t);
    const ConformalMap map = map_to_disk(m, t.positions);
    ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
    EXPECT_EQ(map.distortion.flipped_faces, 0);
    EXPECT_LE(map.distortion.qc_mean, c.qc_mean_at_most);
    EXPECT_LT(map.max_curvature_error, 1e-10);
  }
}

}  // namespace
}  // namespace ricci

#include "ricci/maps/annulus_map.hpp"

namespace ricci {
namespace {

// Concentric planar annulus r0 <= |z| <= 1: `rings` circles of `sectors` vertices, radii evenly
// spaced, quads split along alternating diagonals.
TriangleMesh planar_annulus(double r0, int rings, int sectors) {
  TriangleMesh m;
  for (int r = 0; r <= rings; ++r) {
    const double rad = r0 + (1 - r0) * r / rings;
    for (int s = 0; s < sectors; ++s) {
      const double t = 2 * pi * (s + 0.5 * (r % 2)) / sectors;
      m.positions.emplace_back(rad * std::cos(t), rad * std::sin(t), 0.0);
    }
  }
  auto id = [&](int r, int s) { return r * sectors + (s % sectors); };
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < sectors; ++s) {
      if (r % 2 == 0) {
        m.triangles.push_back({id(r, s), id(r, s + 1), id(r + 1, s)});
        m.triangles.push_back({id(r, s + 1), id(r + 1, s + 1), id(r + 1, s)});
      } else {
        m.triangles.push_back({id(r, s), id(r + 1, s + 1), id(r + 1, s)});
        m.triangles.push_back({id(r, s), id(r, s + 1), id(r + 1, s + 1)});
      }
    }
  return m;
}

TEST(AnnulusMap, ConcentricAnnulusInnerRadiusConverges) {
  const double r0 = 0.4;
  double previous = 1;
  for (int k : {1, 2, 4}) {
    const TriangleMesh a = planar_annulus(r0, 6 * k, 24 * k);
    const SurfaceMesh m(a);
    const AnnulusMap map = map_to_annulus(m, a.positions);
    ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
    EXPECT_EQ(map.distortion.flipped_faces, 0);
    const double error = std::abs(map.inner_radius - r0);
    EXPECT_LT(error, previous) << "resolution " << k;
    previous = error;
    EXPECT_NEAR(*map.modulus, std::log(1 / map.inner_radius) / (2 * pi), 1e-12);
    // The outer boundary lies on the unit circle, the inner one on |z| = r.
    for (const BoundaryLoop& loop : m.boundary_loops()) {
      const bool outer = a.positions[loop.vertices[0].idx].norm() > 0.7;
      for (Vertex v : loop.vertices)
        EXPECT_NEAR(map.vertex_uv[v.idx].norm(), outer ? 1.0 : map.inner_radius, 1e-8);
    }
  }
  EXPECT_LT(previous, 2e-3);
}

TEST(AnnulusMap, ModulusInvariantUnderRigidMotionAndScale) {
  TriangleMesh a = planar_annulus(0.3, 6, 30);
  for (Vec3& p : a.positions) p.z() = 0.2 * p.x() * p.x();  // bend it out of the plane
  const SurfaceMesh m(a);
  TriangleMesh moved = a;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, 1, 0).normalized()).matrix();
  for (Vec3& p : moved.positions) p = 0.125 * (R * p) + Vec3(4, 4, 4);
  const AnnulusMap m1 = map_to_annulus(m, a.positions), m2 = map_to_annulus(m, moved.positions);
  ASSERT_EQ(m1.status, FlowStatus::converged);
  ASSERT_EQ(m2.status, FlowStatus::converged);
  EXPECT_NEAR(*m2.modulus / *m1.modulus, 1, 1e-9);
  EXPECT_EQ(m1.outer_loop, m2.outer_loop);
}

}  // namespace
}  // namespace ricci

namespace ricci {
namespace {

using Complex = std::complex<double>;

TEST(RectangleMap, DevelopableStripIsometricToARectangle) {
  // A strip 30 quads long and 1 high bent around a third of the unit cylinder: every quad is a
  // planar rectangle (chord x 0.1), so the surface is developable and its modulus is exactly
  // 1 / (30 chord).
  TriangleMesh g = test::grid(30, 10, 3.0, 1.0);
  for (Vec3& p : g.positions)
    p = Vec3(std::sin(p.x() * 2 * pi / 9), p.y(), std::cos(p.x() * 2 * pi / 9));
  const SurfaceMesh m(g);
  const ConformalMap map = map_to_rectangle(m, g.positions, {0, 30, 31 * 11 - 1, 31 * 10});
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  const double chord = 2 * std::sin((2 * pi / 3) / 30 / 2);
  EXPECT_NEAR(*map.modulus, 1.0 / (30 * chord), 1e-9);
  EXPECT_NEAR(map.distortion.qc_max, 1.0, 1e-9);
}

// Mobius automorphism of the unit disk sending 0 to a (real).
Vec2 mobius(const Vec2& p, double a) {
  const Complex z(p.x(), p.y()), w = (z + a) / (1.0 + a * z);
  return {w.real(), w.imag()};
}

TEST(AnnulusMap, NonConcentricAnnulusHasTheModulusOfItsMobiusPreimage) {
  // The Mobius image of the concentric annulus 0.4 <= |z| <= 1 lies between the unit circle and
  // an off-centre circle; the map is conformal, so the inner radius is still 0.4.
  double previous = 1;
  for (int k : {1, 2, 4}) {
    TriangleMesh a = planar_annulus(0.4, 6 * k, 24 * k);
    for (Vec3& p : a.positions) {
      const Vec2 q = mobius(Vec2(p.x(), p.y()), 0.35);
      p = Vec3(q.x(), q.y(), 0);
    }
    const SurfaceMesh m(a);
    const AnnulusMap map = map_to_annulus(m, a.positions);
    ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
    EXPECT_EQ(map.distortion.flipped_faces, 0);
    const double error = std::abs(map.inner_radius - 0.4);
    EXPECT_LT(error, previous) << "resolution " << k;
    previous = error;
  }
  EXPECT_LT(previous, 3e-3);
}

TEST(DiskMap, ImageOfTheDiskUnderAUnivalentMapMapsBackByItsInverse) {
  // f(z) = z + 0.3 z^2 is univalent on the unit disk, f(0) = 0, f(1) = 1.3 real: the normalized
  // conformal map of f(disk) (0 -> 0, f(1) -> 1) is f^-1, so each vertex returns to where it was.
  double previous = 1;
  for (int rings : {6, 12, 24}) {
    TriangleMesh d = polar_disk(rings, 6);
    const std::vector<Vec3> original = d.positions;
    for (Vec3& p : d.positions) {
      const Complex z(p.x(), p.y()), w = z + 0.3 * z * z;
      p = Vec3(w.real(), w.imag(), 0);
    }
    const SurfaceMesh m(d);
    DiskMapOptions opt;
    opt.center = 0;
    opt.boundary_vertex = static_cast<int>(d.positions.size()) - 6 * rings;  // angle 0, radius 1
    ASSERT_NEAR(original[opt.boundary_vertex].x(), 1.0, 1e-15);
    const ConformalMap map = map_to_disk(m, d.positions, opt);
    ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
    double error = 0;
    for (Vertex v : m.vertices())
      error = std::max(
          error, (map.vertex_uv[v.idx] - Vec2(original[v.idx].x(), original[v.idx].y())).norm());
    EXPECT_LT(error, previous) << rings << " rings";
    previous = error;
  }
  EXPECT_LT(previous, 1e-2);
}

}  // namespace
}  // namespace ricci

#include "ricci/mesh/subdivide.hpp"

namespace ricci {
namespace {

TEST(RectangleMap, ModulusAgreesAcrossTwoTriangulationsOfOneSurface) {
  // The hemisphere and its midpoint subdivision are the same piecewise-flat surface.
  const TriangleMesh coarse = read_mesh(test::data_dir() / "hemisphere.obj").mesh;
  const TriangleMesh fine = subdivide_midpoint(coarse, 1);
  const SurfaceMesh mc(coarse), mf(fine);
  const auto loop = mc.boundary_loops()[0].vertices;  // original vertices keep their indices
  const std::size_t n = loop.size();
  const std::array<int, 4> corners = {loop[0].idx, loop[n / 4].idx, loop[n / 2].idx,
                                      loop[3 * n / 4].idx};
  const ConformalMap a = map_to_rectangle(mc, coarse.positions, corners);
  const ConformalMap b = map_to_rectangle(mf, fine.positions, corners);
  ASSERT_EQ(a.status, FlowStatus::converged) << a.message;
  ASSERT_EQ(b.status, FlowStatus::converged) << b.message;
  EXPECT_NEAR(*b.modulus / *a.modulus, 1.0, 1e-3);
}

}  // namespace
}  // namespace ricci

#include "ricci/maps/circle_domain_map.hpp"

namespace ricci {
namespace {

void expect_round_circle_domain(const CircleDomainMap& map, const SurfaceMesh& m) {
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  EXPECT_EQ(map.distortion.flipped_faces, 0);
  const std::vector<BoundaryLoop> loops = m.boundary_loops();
  ASSERT_EQ(map.circles.size(), loops.size() - 1);
  for (Vertex v : loops[static_cast<std::size_t>(map.outer_loop)].vertices)
    EXPECT_NEAR(map.vertex_uv[v.idx].norm(), 1.0, 1e-6);
  for (const Circle& c : map.circles) {
    EXPECT_NE(c.boundary, map.outer_loop);
    EXPECT_LT(c.center.norm() + c.radius, 1.0);  // inside the unit disk
    for (Vertex v : loops[static_cast<std::size_t>(c.boundary)].vertices)
      EXPECT_NEAR((map.vertex_uv[v.idx] - c.center).norm() / c.radius, 1.0, 1e-6);
  }
}

TEST(CircleDomainMap, AgreesWithTheAnnulusMapOnAConcentricAnnulus) {
  const TriangleMesh a = planar_annulus(0.4, 24, 96);
  const SurfaceMesh m(a);
  const CircleDomainMap cd = map_to_circle_domain(m, a.positions);
  expect_round_circle_domain(cd, m);
  const AnnulusMap an = map_to_annulus(m, a.positions);
  ASSERT_EQ(an.status, FlowStatus::converged);
  // Two discretizations of the same conformal map: the hole is centred and has radius ~ r0.
  EXPECT_NEAR(cd.circles[0].center.norm(), 0, 1e-3);
  EXPECT_NEAR(cd.circles[0].radius, an.inner_radius, 2e-3);
  EXPECT_NEAR(cd.circles[0].radius, 0.4, 2e-3);
}

TEST(CircleDomainMapShared, MultiplyConnectedMeshesBecomeRoundWithoutFlips) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  for (const char* file : {"twoholeexample.off", "halftunnel.off", "eight_open.off"}) {
    SCOPED_TRACE(file);
    const TriangleMesh t = read_mesh(dir / file).mesh;
    const SurfaceMesh m(t);
    expect_round_circle_domain(map_to_circle_domain(m, t.positions), m);
  }
}

}  // namespace
}  // namespace ricci
