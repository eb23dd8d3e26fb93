// Hyperbolic uniformization (maps/hyperbolic_map.hpp): area 4 pi (g - 1), the Fuchsian relation,
// hyperbolic generators, invariance of traces and systole, on the shipped double torus and every
// closed genus >= 2 mesh of ../shared/meshes.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numbers>

#include "fixtures.hpp"
#include "ricci/error.hpp"
#include "ricci/maps/hyperbolic_map.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/subdivide.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

constexpr double pi = std::numbers::pi;

void expect_uniformized(const HyperbolicMap& map, int genus, double relation_tolerance) {
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  EXPECT_EQ(map.genus, genus);
  EXPECT_NEAR(map.hyperbolic_area / (4 * pi * (genus - 1)), 1, 1e-8);
  EXPECT_LE(map.relation_error, relation_tolerance);
  ASSERT_EQ(static_cast<int>(map.generators.size()), 2 * genus);
  for (const Mobius& g : map.generators) {
    EXPECT_NEAR(std::abs(g.determinant() - 1.0), 0, 1e-12 * g.cwiseAbs2().maxCoeff());
    EXPECT_GT(std::abs(g.trace().real()), 2);  // hyperbolic
  }
  EXPECT_GT(map.systole, 0);
}

TEST(HyperbolicMap, DoubleTorusUniformizes) {
  const TriangleMesh t = read_mesh(test::data_dir() / "double-torus.obj").mesh;
  const SurfaceMesh m(t);
  const HyperbolicMap map = map_to_hyperbolic(m, t.positions);
  expect_uniformized(map, 2, 1e-8);
  EXPECT_TRUE(map.canonical);
  EXPECT_EQ(map.distortion.flipped_faces, 0);
  // The canonical octagon: one vertex cycle, so its interior angles sum to 2 pi and its area
  // (8 - 2) pi - 2 pi is the surface's 4 pi.
  ASSERT_EQ(map.polygon.size(), 8u);
  EXPECT_NEAR(map.polygon_angle_sum, 2 * pi, 1e-9);
  for (const Vec2& p : map.polygon) EXPECT_LT(p.norm(), 1.0);
  for (const Vec2& p : map.corner_uv) EXPECT_LT(p.norm(), 1.0);  // inside the Poincare disk
}

TEST(HyperbolicMap, TracesAndSystoleInvariantUnderRigidMotionAndScale) {
  const TriangleMesh t = read_mesh(test::data_dir() / "double-torus.obj").mesh;
  const SurfaceMesh m(t);
  TriangleMesh moved = t;
  const Eigen::Matrix3d rot =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(-1, 2, 0.5).normalized()).toRotationMatrix();
  for (Vec3& p : moved.positions) p = 0.37 * (rot * p) + Vec3(3, 1, -2);
  const HyperbolicMap a = map_to_hyperbolic(m, t.positions);
  const HyperbolicMap b = map_to_hyperbolic(m, moved.positions);
  ASSERT_EQ(a.generators.size(), b.generators.size());
  for (std::size_t i = 0; i < a.generators.size(); ++i)
    EXPECT_NEAR(std::abs(a.generators[i].trace()), std::abs(b.generators[i].trace()),
                1e-9 * std::abs(a.generators[i].trace()));
  EXPECT_NEAR(a.systole, b.systole, 1e-9);
}

TEST(HyperbolicMap, SystoleAgreesAcrossTriangulations) {
  const TriangleMesh t = read_mesh(test::data_dir() / "double-torus.obj").mesh;
  const TriangleMesh fine = subdivide_midpoint(t);
  const HyperbolicMap a = map_to_hyperbolic(SurfaceMesh(t), t.positions);
  const HyperbolicMap b = map_to_hyperbolic(SurfaceMesh(fine), fine.positions);
  ASSERT_EQ(a.status, FlowStatus::converged);
  ASSERT_EQ(b.status, FlowStatus::converged);
  EXPECT_NEAR(a.systole / b.systole, 1, 1e-2);
}

TEST(HyperbolicMap, RefusesNonNegativeEulerCharacteristic) {
  const TriangleMesh t = test::torus(12, 8);
  EXPECT_THROW(map_to_hyperbolic(SurfaceMesh(t), t.positions), TopologyError);
}

TEST(HyperbolicMap, SurfacesWithBoundaryGetGeodesicBoundariesThroughTheDouble) {
  // A planar square with two square holes symmetric under the half-turn: a pair of pants
  // (chi = -1). Its hyperbolic metric has area 2 pi and the two holes equal geodesic lengths.
  const TriangleMesh m = test::square_with_two_holes();
  const SurfaceMesh mesh(m);
  const HyperbolicMap map = map_to_hyperbolic(mesh, m.positions);
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  EXPECT_TRUE(map.doubled);
  EXPECT_NEAR(map.hyperbolic_area, 2 * pi, 1e-8);
  EXPECT_LE(map.relation_error, 1e-8);
  ASSERT_EQ(map.boundary_lengths.size(), 3u);
  const std::vector<BoundaryLoop> loops = mesh.boundary_loops();
  std::vector<double> holes;
  for (std::size_t k = 0; k < loops.size(); ++k) {
    EXPECT_GT(map.boundary_lengths[k], 0);
    if (loops[k].vertices.size() < 40) holes.push_back(map.boundary_lengths[k]);
  }
  ASSERT_EQ(holes.size(), 2u);
  EXPECT_NEAR(holes[0], holes[1], 1e-8);
  // Faces on the chords split for the double are reassembled from their pieces. Only an ear (a
  // face whose three vertices are consecutive on one boundary) may come out inverted: on a
  // geodesic boundary its three vertices lie on one geodesic, a circular arc in the disk, so
  // its straight drawing is a sliver inverted by at most the arc's sagitta (area below 1e-3 of
  // the squared edge; measured 1.7e-4 here).
  int inverted = 0;
  for (Face f : mesh.faces()) {
    const auto vs = mesh.face_vertices(f);
    const Vec2 a = map.corner_uv[3 * f.idx], b = map.corner_uv[3 * f.idx + 1],
               c = map.corner_uv[3 * f.idx + 2];
    const double area2 = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    if (area2 > 0) continue;
    ++inverted;
    for (Vertex v : vs) EXPECT_TRUE(mesh.is_boundary(v)) << "face " << f.idx;
    EXPECT_LT(std::abs(area2), 1e-3 * (b - a).squaredNorm()) << "face " << f.idx;
  }
  EXPECT_EQ(inverted, map.distortion.flipped_faces);
  EXPECT_LE(inverted, 2);  // this mesh has two ears on its outer boundary
}

TEST(HyperbolicMap, PuncturedTorusHasAreaTwoPi) {
  TriangleMesh t = test::torus(24, 12);
  t.triangles.pop_back();
  const HyperbolicMap map = map_to_hyperbolic(SurfaceMesh(t), t.positions);
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  EXPECT_EQ(map.genus, 1);
  EXPECT_NEAR(map.hyperbolic_area, 2 * pi, 1e-8);
  EXPECT_EQ(map.boundary_lengths.size(), 1u);
}

TEST(HyperbolicMapShared, EveryClosedHigherGenusMesh) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  struct Case {
    const char* file;
    int genus;
    double relation;  // measured: botijo 6.6e-9, adis16480 (genus 24, CAD needles) 5e-4
  };
  for (const Case& c : {Case{"hyperbolic_convergence_model.obj", 2, 1e-8},
                        Case{"double-torus.obj", 2, 1e-8}, Case{"3holes.off", 3, 1e-8},
                        Case{"fertility.off", 4, 1e-8}, Case{"botijo.off", 5, 1e-8},
                        Case{"adis16480.stl", 24, 5e-3}}) {
    SCOPED_TRACE(c.file);
    const TriangleMesh t = read_mesh(dir / c.file).mesh;
    const SurfaceMesh m(t);
    const HyperbolicMap map = map_to_hyperbolic(m, t.positions);
    expect_uniformized(map, c.genus, c.relation);
    if (map.canonical) {
      EXPECT_EQ(map.polygon.size(), static_cast<std::size_t>(4 * c.genus));
      EXPECT_NEAR(map.polygon_angle_sum, 2 * pi, 1e-8);
    }
    if (!map.used_flips) {
      EXPECT_EQ(map.distortion.flipped_faces, 0);
    }
  }
}

}  // namespace
}  // namespace ricci
