// The flow on every manifold mesh of ../shared/meshes up to 200k faces (issue 3's acceptance):
// E2 vertex scaling with Ptolemy flips (uniform on closed meshes, flat with fixed boundary
// otherwise), H2 flat on closed genus >= 2 with area -2 pi chi, S2 flat on closed genus 0 with area
// 4 pi, and E2 tangential and inversive-distance circle packing; all to max |Kbar - K| <= 1e-10.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "ricci/flow/ricci_flow.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/validate.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

constexpr double pi = std::numbers::pi;

struct Case {
  std::string name;
  SurfaceMesh mesh;
  EdgeData<double> lengths;
  int genus = 0;
  bool closed = true;
};

// The manifold meshes up to 200k faces, loaded once.
const std::vector<Case>& cases() {
  static const std::vector<Case> all = [] {
    std::vector<Case> out;
    const auto dir = test::shared_meshes_dir();
    if (dir.empty()) return out;
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      const std::string ext = entry.path().extension().string();
      if (ext == ".obj" || ext == ".off" || ext == ".ply" || ext == ".stl")
        files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& path : files) {
      const ReadResult file = read_mesh(path);
      if (file.mesh.num_faces() > 200000 || !validate_mesh(file.mesh).is_oriented_manifold()) continue;
      Case c;
      c.name = path.filename().string();
      c.mesh = SurfaceMesh(file.mesh);
      c.lengths = edge_lengths(c.mesh, file.mesh.positions);
      int components = 0;
      c.mesh.vertex_components(&components);
      if (components != 1) continue;
      c.genus = c.mesh.component_topology()[0].genus;
      c.closed = c.mesh.num_boundary_loops() == 0;
      out.push_back(std::move(c));
    }
    return out;
  }();
  return all;
}

void expect_converged(const FlowResult& r, const std::string& what) {
  EXPECT_EQ(r.status, FlowStatus::converged) << what << ": " << r.message;
  EXPECT_LE(r.max_curvature_error, 1e-10) << what;
  EXPECT_LE(r.newton_iterations, 30) << what;
}

TEST(FlowShared, EuclideanVertexScalingOnEveryManifoldMesh) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  ASSERT_GE(cases().size(), 25u);
  for (const Case& c : cases()) {
    const CurvatureTargets t = c.closed ? uniform_targets(c.mesh) : flat_targets(c.mesh, true);
    expect_converged(ricci_flow(c.mesh, c.lengths, Geometry::euclidean, Scheme::yamabe, t), c.name);
  }
}

TEST(FlowShared, HyperbolicOnClosedHigherGenus) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  int tested = 0;
  for (const Case& c : cases()) {
    if (!c.closed || c.genus < 2) continue;
    ++tested;
    const CurvatureTargets t = flat_targets(c.mesh, false);
    const FlowResult r =
        ricci_flow(c.mesh, initial_lengths(c.mesh, c.lengths, Geometry::hyperbolic, t),
                   Geometry::hyperbolic, Scheme::yamabe, t);
    expect_converged(r, c.name);
    EXPECT_NEAR(r.area / (-2 * pi * c.mesh.euler_characteristic()), 1.0, 1e-9) << c.name;
  }
  EXPECT_GE(tested, 5);
}

TEST(FlowShared, SphericalOnClosedGenusZero) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  int tested = 0;
  for (const Case& c : cases()) {
    if (!c.closed || c.genus != 0) continue;
    ++tested;
    const CurvatureTargets t = flat_targets(c.mesh, false);
    const FlowResult r =
        ricci_flow(c.mesh, initial_lengths(c.mesh, c.lengths, Geometry::spherical, t),
                   Geometry::spherical, Scheme::yamabe, t);
    expect_converged(r, c.name);
    EXPECT_NEAR(r.area / (4 * pi), 1.0, 1e-9) << c.name;
  }
  EXPECT_GE(tested, 6);
}

// Circle packings on closed and disk meshes: converge, or say exactly why not.
void circle_packing(Scheme scheme) {
  int converged = 0;
  for (const Case& c : cases()) {
    if (!(c.closed && c.genus <= 1) &&
        !(!c.closed && c.genus == 0 && c.mesh.num_boundary_loops() == 1))
      continue;
    const CurvatureTargets t = c.closed ? uniform_targets(c.mesh) : flat_targets(c.mesh, true);
    const FlowResult r = ricci_flow(c.mesh, c.lengths, Geometry::euclidean, scheme, t);
    if (r.status == FlowStatus::converged) {
      ++converged;
      EXPECT_LE(r.max_curvature_error, 1e-10) << c.name;
    } else {
      EXPECT_FALSE(r.message.empty()) << c.name;
      ADD_FAILURE() << to_string(scheme) << " on " << c.name << ": " << r.message;
    }
  }
  EXPECT_GE(converged, 10);
}

TEST(FlowShared, TangentialCirclePacking) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  circle_packing(Scheme::tangential);
}

TEST(FlowShared, InversiveDistanceCirclePacking) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  circle_packing(Scheme::inversive);
}

}  // namespace
}  // namespace ricci
