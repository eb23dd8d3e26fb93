// Isometric embedding in the plane of a flat (E2) metric given by edge lengths on a triangulation
// (possibly intrinsic, with loops and multiple edges): triangles are developed one by one across
// the edges of a breadth-first spanning tree of the dual graph, so the chain of developed
// triangles from the root to any face - along which rounding accumulates - is as short as the
// dual graph allows. Each triangle's third vertex is placed from the shared edge by the cosine
// law, in the half-angle form (triangle.hpp), so needles and caps keep their accuracy.
//
// Edges marked in `cut` are not crossed: a cut surface (a topological disk after cutting) lays
// out as one piece, and the corners on the two sides of a cut edge get different positions,
// related by the holonomy of the metric (identity for a flat disk, a translation for a flat
// cylinder strip, ...).
#pragma once

#include "ricci/mesh/surface_mesh.hpp"

namespace ricci {

struct FlatLayout {
  CornerData<Vec2> corner;  // position of corner 3f + k
  // Position of each vertex: that of its corner reached first (the vertex's own position when the
  // layout has no seams); vertices without faces get (0, 0).
  VertexData<Vec2> vertex;
  // Largest distance between the positions of two corners of one vertex that are joined across a
  // non-cut edge: the rounding error of the layout (0 up to rounding for a flat disk).
  double max_mismatch = 0;
  int components = 0;  // laid out separately (each from its smallest face)
};

// Precondition: lengths satisfy the triangle inequality on every face (a valid E2 metric).
// Throws InvalidInput for a wrong number of lengths or an invalid face (naming it). O(F).
FlatLayout layout_flat(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                       const EdgeData<char>& cut = {});

}  // namespace ricci
