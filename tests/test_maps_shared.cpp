// Every disk, annulus and multiply connected mesh of ../shared/meshes that is an orientable
// manifold as stored maps onto its canonical domain with zero flipped faces, its boundaries on
// their circles; the maze, whose disk map crowds beyond double precision, says so.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "ricci/maps/annulus_map.hpp"
#include "ricci/maps/circle_domain_map.hpp"
#include "ricci/maps/disk_map.hpp"
#include "ricci/maps/free_boundary_map.hpp"
#include "ricci/maps/sphere_map.hpp"
#include "ricci/mesh/io.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

struct Case {
  const char* file;
  const char* target;
};

bool is_ear_tip(const ConformalMap& map, Vertex v) {
  return std::find(map.ear_tips.begin(), map.ear_tips.end(), v.idx) != map.ear_tips.end();
}

class SharedMap : public ::testing::TestWithParam<Case> {};

TEST_P(SharedMap, ZeroFlippedFacesAndRoundBoundaries) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  const Case c = GetParam();
  const TriangleMesh t = read_mesh(dir / c.file).mesh;
  const SurfaceMesh m(t);
  const std::vector<BoundaryLoop> loops = m.boundary_loops();
  const std::string target = c.target;
  ConformalMap map;
  std::vector<Circle> circles;
  int outer = 0;
  if (target == "disk") {
    map = map_to_disk(m, t.positions);
  } else if (target == "annulus") {
    const AnnulusMap a = map_to_annulus(m, t.positions);
    map = a;
    outer = a.outer_loop;
    circles.push_back({Vec2::Zero(), a.inner_radius, 1 - a.outer_loop});
  } else {
    const CircleDomainMap cd = map_to_circle_domain(m, t.positions);
    map = cd;
    outer = cd.outer_loop;
    circles = cd.circles;
  }
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  EXPECT_LE(map.max_curvature_error, 1e-10);
  EXPECT_EQ(map.distortion.flipped_faces, 0);
  EXPECT_EQ(map.distortion.degenerate_faces, 0);
  for (const Vec2& p : map.corner_uv) ASSERT_TRUE(std::isfinite(p.x()) && std::isfinite(p.y()));
  for (Vertex v : loops[static_cast<std::size_t>(outer)].vertices)
    EXPECT_NEAR(map.vertex_uv[v.idx].norm(), 1.0, 1e-6) << "outer vertex " << v.idx;
  for (const Circle& circle : circles)
    for (Vertex v : loops[static_cast<std::size_t>(circle.boundary)].vertices)
      if (!is_ear_tip(map, v)) {
        EXPECT_NEAR((map.vertex_uv[v.idx] - circle.center).norm() / circle.radius, 1.0, 1e-6)
            << "vertex " << v.idx << " of loop " << circle.boundary;
      }
}

INSTANTIATE_TEST_SUITE_P(
    Meshes, SharedMap,
    ::testing::Values(Case{"cat_head.obj", "disk"}, Case{"hemisphere.obj", "disk"},
                      Case{"face.obj", "disk"}, Case{"camelhead.off", "disk"},
                      Case{"fertility_cut.obj", "disk"}, Case{"annulus.obj", "annulus"},
                      Case{"annulus_swn.obj", "annulus"}, Case{"lettera.off", "annulus"},
                      Case{"twoholeexample.off", "circle"}, Case{"halftunnel.off", "circle"},
                      Case{"eight_open.off", "circle"}, Case{"beetle.obj", "circle"},
                      Case{"stanford-bunny.obj", "circle"}),
    [](const ::testing::TestParamInfo<Case>& p) {
      std::string name = p.param.file;
      std::replace_if(name.begin(), name.end(), [](char ch) { return !std::isalnum(ch); }, '_');
      return name;
    });

// Camelhead's metric is blocked on its input triangulation (slivers at the triangle inequality):
// the attempt without flips crawls at step lengths 1/16, 1/32, ... and must be given up after
// two such steps (flat_flow: two consecutive steps below 1/8), the flip flow then converging.
TEST(SharedMapStall, BlockedDiskFlowIsAbandonedAfterTwoCrawlingSteps) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  const TriangleMesh t = read_mesh(dir / "camelhead.off").mesh;
  const SurfaceMesh m(t);
  DiskMapOptions options;
  std::vector<FlowProgress> steps;
  options.progress = [&steps](const FlowProgress& p) { steps.push_back(p); };
  const ConformalMap map = map_to_disk(m, t.positions, options);
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  EXPECT_TRUE(map.used_flips);
  int exact = 0;
  for (const FlowProgress& p : steps)
    if (p.phase == "exact, no flips") {
      ++exact;
      EXPECT_LT(p.step, 1.0 / 8) << "step " << p.iteration;
    }
  EXPECT_EQ(exact, 2);
  EXPECT_EQ(static_cast<int>(steps.size()), map.newton_iterations);
}

// The converse: where the input triangulation carries the exact map, the shorter stall rule must
// not send the flow to flips (the disk maps of face and hemisphere, the sphere map of spot, whose
// first step is damped to 1/2), and the map reaches its targets.
TEST(SharedMapStall, ExactFlowsAreNotAbandoned) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  for (const char* file : {"face.obj", "hemisphere.obj"}) {
    const TriangleMesh t = read_mesh(dir / file).mesh;
    const ConformalMap map = map_to_disk(SurfaceMesh(t), t.positions);
    ASSERT_EQ(map.status, FlowStatus::converged) << file << ": " << map.message;
    EXPECT_FALSE(map.used_flips) << file;
    EXPECT_LE(map.max_curvature_error, 1e-10) << file;
  }
  const TriangleMesh spot = read_mesh(dir / "spot_lowres.obj").mesh;
  const SphereMap sphere = map_to_sphere(SurfaceMesh(spot), spot.positions);
  ASSERT_EQ(sphere.status, FlowStatus::converged) << sphere.message;
  EXPECT_FALSE(sphere.used_flips);
  EXPECT_LE(sphere.max_curvature_error, 1e-10);
}

TEST(SharedMapCrowding, MazeDiskMapSaysItCrowds) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  const TriangleMesh t = read_mesh(dir / "maze.obj").mesh;
  const SurfaceMesh m(t);
  const ConformalMap map = map_to_disk(m, t.positions);
  ASSERT_NE(map.status, FlowStatus::converged);
  EXPECT_NE(map.message.find("crowds"), std::string::npos) << map.message;
  EXPECT_NE(map.message.find("harmonic measure"), std::string::npos) << map.message;
}

TEST(SharedMapCrowding, MazeFlattensWithFreeBoundaryInOneSheet) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  const TriangleMesh t = read_mesh(dir / "maze.obj").mesh;
  const SurfaceMesh m(t);
  const FreeBoundaryMap map = map_free_boundary(m, t.positions);
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  EXPECT_FALSE(map.overlap);
  EXPECT_EQ(map.distortion.flipped_faces, 0);
  EXPECT_TRUE(map.crowded_faces.empty());
  // The maze is developable away from its wall edges: the flattening is nearly isometric, and the
  // boundary keeps its length (u = 0 there).
  EXPECT_LT(map.distortion.qc_max, 1.001);
  double input_boundary = 0;
  for (const BoundaryLoop& loop : m.boundary_loops())
    for (std::size_t k = 0; k < loop.vertices.size(); ++k)
      input_boundary += (t.positions[loop.vertices[(k + 1) % loop.vertices.size()].idx] -
                         t.positions[loop.vertices[k].idx])
                            .norm();
  EXPECT_NEAR(map.boundary_length, input_boundary, 1e-9 * input_boundary);
}

}  // namespace
}  // namespace ricci
