// Flat metrics with cone singularities (maps/cone_map.hpp): the laid-out cone angles equal the
// requested ones, on a sphere, a torus, a double torus and a disk; Gauss-Bonnet violations and
// bad cone lists are refused by name.
#include <gtest/gtest.h>

#include <fstream>
#include <numbers>

#include "fixtures.hpp"
#include "ricci/error.hpp"
#include "ricci/maps/cone_map.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/subdivide.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

constexpr double pi = std::numbers::pi;

void expect_cones(const TriangleMesh& t, const std::vector<Cone>& cones) {
  const SurfaceMesh m(t);
  const ConeMap map = map_with_cones(m, t.positions, cones);
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  ASSERT_EQ(map.laid_out.size(), cones.size());
  for (std::size_t i = 0; i < cones.size(); ++i)
    EXPECT_NEAR(map.laid_out[i], cones[i].angle, 1e-9) << "cone at vertex " << cones[i].vertex;
  EXPECT_LE(map.max_cone_error, 1e-9);
  if (!map.used_flips) {
    EXPECT_EQ(map.distortion.flipped_faces, 0);
  }
}

TEST(ConeMap, SubdividedTetrahedronIsItsOwnPillowcase) {
  // The regular tetrahedron is flat with four cones of angle pi; subdivided, the flow keeps it.
  const TriangleMesh t = subdivide_midpoint(test::tetrahedron(), 3);
  expect_cones(t, {{0, pi}, {1, pi}, {2, pi}, {3, pi}});
  const SurfaceMesh m(t);
  const ConeMap map = map_with_cones(m, t.positions, {{0, pi}, {1, pi}, {2, pi}, {3, pi}});
  EXPECT_NEAR(map.distortion.qc_max, 1, 1e-9);  // the layout is the net of the tetrahedron
}

TEST(ConeMap, SphereWithFourCones) {
  const TriangleMesh t = read_mesh(test::data_dir() / "spot_lowres.obj").mesh;
  expect_cones(t, {{10, pi}, {200, pi / 2}, {400, 3 * pi / 2}, {600, pi}});
}

TEST(ConeMap, TorusWithAPairOfCones) {
  expect_cones(test::torus(40, 20), {{0, 3 * pi}, {410, pi}});
}

TEST(ConeMap, DoubleTorusWithOneCone) {
  // chi = -2: a single cone of angle 6 pi carries all the curvature.
  expect_cones(read_mesh(test::data_dir() / "double-torus.obj").mesh, {{100, 6 * pi}});
}

TEST(ConeMap, DiskWithAnInteriorCone) {
  const TriangleMesh t = read_mesh(test::data_dir() / "hemisphere.obj").mesh;
  expect_cones(t, {{111, pi / 2}});
}

TEST(ConeMap, RefusesWhatGaussBonnetForbidsAndBadCones) {
  const TriangleMesh t = subdivide_midpoint(test::tetrahedron(), 1);
  const SurfaceMesh m(t);
  try {
    map_with_cones(m, t.positions, {{0, pi}, {1, pi}, {2, pi}});
    FAIL() << "expected a Gauss-Bonnet refusal";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("Gauss-Bonnet"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("9.42477796"), std::string::npos) << e.what();  // 3 pi
  }
  EXPECT_THROW(map_with_cones(m, t.positions, {{0, -1.0}}), InvalidInput);
  EXPECT_THROW(map_with_cones(m, t.positions, {{0, pi}, {0, pi}}), InvalidInput);
  EXPECT_THROW(map_with_cones(m, t.positions, {{999, pi}}), InvalidInput);
}

TEST(ConeMap, ReadsConeFilesAndRejectsMalformedOnes) {
  const auto path = std::filesystem::temp_directory_path() / "ricci_cones_test.txt";
  {
    std::ofstream out(path);
    out << "# vertex angle\n0 3.14159\n\n5 1.5  # a comment\n";
  }
  const std::vector<Cone> c = read_cones(path.string());
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[1].vertex, 5);
  EXPECT_DOUBLE_EQ(c[1].angle, 1.5);
  {
    std::ofstream out(path);
    out << "0 3.14 extra\n";
  }
  EXPECT_THROW(read_cones(path.string()), FormatError);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace ricci
