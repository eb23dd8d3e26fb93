// The plain face-vertex form of a triangle mesh: what readers return, writers take, and the
// Python module exchanges as (V: n x 3 double, F: m x 3 int) arrays. No connectivity is built
// and nothing is assumed: it may be non-manifold, have duplicate or unreferenced vertices, or
// degenerate faces. Validation (validate.hpp) says which; SurfaceMesh needs a manifold.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

namespace ricci {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Triangle = std::array<int, 3>;

struct TriangleMesh {
  std::vector<Vec3> positions;
  std::vector<Triangle> triangles;  // 0-based vertex indices, counter-clockwise = outward

  int num_vertices() const { return static_cast<int>(positions.size()); }
  int num_faces() const { return static_cast<int>(triangles.size()); }
};

}  // namespace ricci
