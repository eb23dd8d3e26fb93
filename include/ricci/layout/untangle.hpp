// Repairs the flipped faces of a straight planar drawing of a triangle mesh (vertex positions),
// moving as few vertices as it can. Used by the maps when Delaunay flips were needed: the vertex
// images then come from another triangulation, and a few input faces drawn straight between them
// may come out inverted.
//
// 1. Ears. A flipped face whose three vertices are pinned, one of them (b, on a hole) having no other face,
//    lies across a chord (a, c) of a round hole with b on the arc: its straight image is inside
//    the hole with the wrong orientation, whatever the metric. b is reflected across the line
//    (a, c), into the hole; no other face moves. (b then leaves the circle by twice the sagitta.)
// 2. Convex combinations (Tutte 1963, Floater 2003). The free vertices within k rings of a flipped
//    face are placed at the convex combinations of their neighbours
//        sum_j w_ij (x_i - x_j) = 0,   w_ij = (tan(alpha_ij / 2) + tan(beta_ij / 2)) / |x_i - x_j|,
//    the mean value weights (Floater 2003) measured in the drawing itself (unsigned angles at i of
//    the two faces on edge ij), with every other vertex held. Mean value weights reproduce a
//    vertex whose star is already a valid planar star, so the conformal drawing stays where it is
//    valid; they are positive, so once the region is every free vertex and the pinned ones form a
//    strictly convex polygon (the disk map's boundary on its circle) the result is an embedding by
//    Tutte's theorem. k = 1, 2, 4, ... until no face is flipped or the region is every free vertex.
#pragma once

#include <vector>

#include "ricci/mesh/surface_mesh.hpp"

namespace ricci {

struct UntangleResult {
  int flipped_before = 0;  // faces with signed area <= 0 in the input drawing
  int flipped_after = 0;
  std::vector<int> ear_tips;  // vertices reflected as ear tips
  int moved_vertices = 0;  // free vertices re-placed by the last convex-combination solve
  int rings = 0;           // k of the last solve (0: none was needed)
};

// uv: one position per vertex (updated in place); pinned: per vertex, 0 = free, 1 = never moved
// (the outer boundary), 2 = moved only as the tip of an ear (the boundary of a hole). Throws InvalidInput for wrong sizes. O(F) per round plus one
// sparse LU of the region's system.
UntangleResult untangle(const SurfaceMesh& mesh, std::vector<Vec2>& uv,
                        const std::vector<char>& pinned);

}  // namespace ricci
