// Flat tori (maps/torus_map.hpp): the torus of revolution's modulus in closed form, the SL(2, Z)
// reduction, seams that are deck translations, invariance under rigid motion and scaling, and two
// triangulations agreeing; every closed genus-1 mesh of ../shared/meshes.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "fixtures.hpp"
#include "ricci/error.hpp"
#include "ricci/maps/torus_map.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/subdivide.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

using Complex = std::complex<double>;

// The corners of one input vertex differ by lattice vectors m + n tau_reduced (integers m, n).
void expect_seams_are_deck_translations(const TorusMap& map, const SurfaceMesh& mesh) {
  const Complex tau = map.tau_reduced;
  for (Edge e : mesh.edges()) {
    if (mesh.is_boundary(e)) continue;
    const Halfedge h = SurfaceMesh::halfedge(e);
    for (Halfedge x : {h, SurfaceMesh::twin(h)}) {
      // Corner of tail(x) in face(x) and in the face across.
      const Corner a = mesh.corner(x), b = mesh.corner(mesh.next(SurfaceMesh::twin(x)));
      const Vec2 d = map.corner_uv[b.idx] - map.corner_uv[a.idx];
      // d = m + n tau
      const double n = d.y() / tau.imag();
      const double m = d.x() - n * tau.real();
      EXPECT_NEAR(n, std::round(n), 1e-8) << "edge " << e.idx;
      EXPECT_NEAR(m, std::round(m), 1e-8) << "edge " << e.idx;
    }
  }
}

double revolution_error(int n, int m) {
  const double R = 2, r = 1;
  const TriangleMesh t = test::torus(n, m, R, r);
  const SurfaceMesh mesh(t);
  const TorusMap map = map_to_torus(mesh, t.positions);
  EXPECT_EQ(map.status, FlowStatus::converged) << map.message;
  EXPECT_EQ(map.distortion.flipped_faces, 0);
  expect_seams_are_deck_translations(map, mesh);
  const double s = std::sqrt(R * R - r * r) / r;
  const Complex expect(0, std::max(s, 1 / s));
  return std::abs(map.tau_reduced - expect) / std::abs(expect);
}

TEST(TorusMap, TorusOfRevolutionHasTauISqrtOfRSquaredMinusRSquaredOverR) {
  const double coarse = revolution_error(70, 35);   // 4900 faces
  const double fine = revolution_error(140, 70);    // 19600 faces
  EXPECT_LT(fine, 5e-3);
  EXPECT_LT(fine, 0.5 * coarse);
}

TEST(TorusMap, ReduceModulusLandsInTheFundamentalDomainOfTheSameOrbit) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> k(-3, 3);
  const Complex tau0(0.23, 1.7);
  for (int trial = 0; trial < 50; ++trial) {
    // A random element of SL(2, Z): a product of T^k and S.
    Complex tau = tau0;
    for (int step = 0; step < 4; ++step) {
      tau += double(k(rng));
      tau = -1.0 / tau;
    }
    const Complex red = reduce_modulus(tau);
    EXPECT_LE(std::abs(red.real()), 0.5 + 1e-12);
    EXPECT_GE(std::abs(red), 1 - 1e-12);
    EXPECT_NEAR(std::abs(red - tau0), 0, 1e-9);
  }
}

TEST(TorusMap, InvariantUnderRigidMotionAndScale) {
  const TriangleMesh t = test::torus(40, 20, 3, 1);
  const SurfaceMesh mesh(t);
  const TorusMap a = map_to_torus(mesh, t.positions);
  TriangleMesh moved = t;
  const Eigen::Matrix3d rot =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (Vec3& p : moved.positions) p = 4.5 * (rot * p) + Vec3(1, -2, 7);
  const TorusMap b = map_to_torus(mesh, moved.positions);
  ASSERT_EQ(a.status, FlowStatus::converged);
  ASSERT_EQ(b.status, FlowStatus::converged);
  EXPECT_NEAR(std::abs(a.tau_reduced - b.tau_reduced), 0, 1e-9);
  EXPECT_NEAR(std::abs(b.period1), 4.5 * std::abs(a.period1), 1e-8 * std::abs(b.period1));
}

TEST(TorusMap, TwoTriangulationsOfOneTorusAgree) {
  const TriangleMesh t = test::torus(60, 30, 2.5, 1);
  const TriangleMesh fine = subdivide_midpoint(t);  // midpoints off the surface: still a torus
  const SurfaceMesh m1(t), m2(fine);
  const TorusMap a = map_to_torus(m1, t.positions);
  const TorusMap b = map_to_torus(m2, fine.positions);
  ASSERT_EQ(a.status, FlowStatus::converged);
  ASSERT_EQ(b.status, FlowStatus::converged);
  EXPECT_NEAR(std::abs(a.tau_reduced - b.tau_reduced) / std::abs(a.tau_reduced), 0, 1e-2);
}

TEST(TorusMap, TorusWithHolesHasRoundHolesAndInvariantTau) {
  // A torus of revolution with two holes cut out (faces removed around two vertices).
  TriangleMesh t = test::torus(48, 24, 2, 1);
  std::vector<Triangle> kept;
  for (const Triangle& f : t.triangles) {
    bool near = false;
    for (int v : f) near = near || v == 5 * 48 + 10 || v == 15 * 48 + 30;
    if (!near) kept.push_back(f);
  }
  t.triangles = kept;
  const SurfaceMesh m(t);
  const TorusMap map = map_to_torus(m, t.positions);
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  EXPECT_EQ(map.distortion.flipped_faces, 0);
  ASSERT_EQ(map.holes.size(), 2u);
  for (std::size_t k = 0; k < map.holes.size(); ++k) {
    EXPECT_GT(map.holes[k].radius, 0);
    for (const Vec2& p : map.hole_points[k])
      EXPECT_NEAR((p - map.holes[k].center).norm() / map.holes[k].radius, 1, 1e-6);
  }
  expect_seams_are_deck_translations(map, m);
  TriangleMesh scaled = t;
  for (Vec3& p : scaled.positions) p *= 2.5;
  const TorusMap b = map_to_torus(m, scaled.positions);
  ASSERT_EQ(b.status, FlowStatus::converged);
  EXPECT_NEAR(std::abs(map.tau_reduced - b.tau_reduced), 0, 1e-9);
  // Small holes barely change the modulus of the torus of revolution (i sqrt 3).
  EXPECT_NEAR(map.tau_reduced.imag(), std::sqrt(3.0), 0.05);
}

TEST(TorusMap, RefusesOtherGenera) {
  const TriangleMesh t = test::tetrahedron();
  EXPECT_THROW(map_to_torus(SurfaceMesh(t), t.positions), TopologyError);
}

TEST(TorusMapShared, EveryClosedGenusOneMesh) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  for (const char* file : {"toruscoarse.obj", "bob_small.ply", "torus.obj", "knot.obj", "kitten.obj"}) {
    SCOPED_TRACE(file);
    const TriangleMesh t = read_mesh(dir / file).mesh;
    const SurfaceMesh mesh(t);
    const TorusMap map = map_to_torus(mesh, t.positions);
    ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
    EXPECT_LE(map.max_curvature_error, 1e-10);
    EXPECT_EQ(map.distortion.flipped_faces, 0);
    EXPECT_GT(map.tau_reduced.imag(), 0.8);
    expect_seams_are_deck_translations(map, mesh);
  }
}

}  // namespace
}  // namespace ricci
