// Isometric embedding on the unit sphere of a spherical (S2) metric given by edge lengths (arc
// lengths on the unit sphere) on a triangulation, possibly intrinsic with loops and multiple
// edges: triangles are developed one by one across the edges of a breadth-first spanning tree of
// the dual graph, as in flat_layout.hpp, so the chain of developed triangles from the root to any
// face - along which rounding accumulates - is as short as the dual graph allows.
//
// The third vertex C of a triangle is placed from the developed edge A -> B by rotating about A:
// with t the unit tangent at A of the great circle towards B and A x t the tangent to its left
// (seen from outside the sphere),
//     C = cos(b) A + sin(b) (cos(alpha) t + sin(alpha) A x t),
// b = |AC| and alpha the triangle's angle at A from the spherical half-angle law
// (geometry/triangle.hpp), never acos of a rounded cosine; t = (A x B) x A / |A x B| needs no
// subtraction of nearly equal numbers. C lies on the left of A -> B, so faces come out
// counter-clockwise seen from outside, the orientation of the input.
//
// A spherical metric with curvature 0 at every vertex on a closed genus-0 surface (total area
// 4 pi) is the unit sphere itself: every vertex's corners land on one point, up to rounding.
#pragma once

#include "ricci/mesh/surface_mesh.hpp"

namespace ricci {

struct SphereLayout {
  CornerData<Vec3> corner;  // position of corner 3f + k, on the unit sphere
  // Position of each vertex: that of its corner reached first; vertices without faces get
  // (0, 0, 0).
  VertexData<Vec3> vertex;
  // Largest (chordal) distance between the positions of two corners of one vertex that are
  // joined across an edge: the rounding error of the layout for a metric of curvature 0 on a
  // topological sphere; for other metrics it measures their curvature and holonomy.
  double max_mismatch = 0;
  int components = 0;  // laid out separately (each from its first face, A at the north pole)
};

// Precondition: lengths are a valid S2 metric on every face (positive, triangle inequality,
// perimeter below 2 pi). Throws InvalidInput for a wrong number of lengths or an invalid face
// (naming it). O(F).
SphereLayout layout_spherical(const SurfaceMesh& mesh, const EdgeData<double>& lengths);

}  // namespace ricci
