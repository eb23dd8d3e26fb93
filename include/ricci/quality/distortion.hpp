// Distortion of a map from a triangle mesh in R^3 to the plane, face by face (DESIGN.md section
// 5): the linear map from each input triangle (in its own plane) to its image has singular values
// s1 >= s2; K = s1 / s2 is the quasi-conformal dilatation (1: conformal), s1 s2 the area ratio,
// and the image is flipped when its signed area is negative.
#pragma once

#include <span>
#include <vector>

#include "ricci/mesh/triangle_mesh.hpp"

namespace ricci {

struct Distortion {
  double qc_mean = 1;  // area-weighted mean of K over the input area
  double qc_max = 1;
  double angle_mean = 0;  // mean and max over corners of |image angle - input angle|, radians
  double angle_max = 0;
  // Area-weighted standard deviation of log(area ratio / mean ratio): 0 for a map that scales
  // every face alike.
  double log_area_std = 0;
  int flipped_faces = 0;        // negative signed area in the image
  int degenerate_faces = 0;     // zero-area image or input face (K infinite; not in the means)
  std::vector<double> face_qc;  // K per face (infinity where degenerate)
};

// `corner_uv` holds 3 image points per face, in face order (size 3 * faces). Faces whose input
// triangle has zero area are skipped (counted as degenerate). Throws InvalidInput for a wrong
// size. O(F).
Distortion measure_distortion(const TriangleMesh& mesh, std::span<const Vec2> corner_uv);
// The same for the faces `triangles` over `positions`, without a TriangleMesh to hold them.
Distortion measure_distortion(std::span<const Vec3> positions, std::span<const Triangle> triangles,
                              std::span<const Vec2> corner_uv);

}  // namespace ricci
