// Midpoint (1-to-4) subdivision without smoothing: every edge gets its midpoint, every triangle
// four children. The surface does not move, so a refined mesh is the same piecewise-flat surface
// with 4x the faces: what convergence tests and scaling benchmarks need.
#pragma once

#include "ricci/mesh/triangle_mesh.hpp"

namespace ricci {

// Faces with out-of-range indices or repeated vertices are dropped. New vertices follow the
// input's, in edge order. O(F log F) per level.
TriangleMesh subdivide_midpoint(const TriangleMesh& mesh, int levels = 1);

}  // namespace ricci
