// Internal: the undirected edges of a face list with their incident face sides, built without
// hashing in O(F) memory (bucket by smaller vertex, sort each small bucket). Shared by SurfaceMesh
// construction, validation, repair and the orientation-free topology summary, which must agree on
// what an edge is.
#pragma once

#include <array>
#include <span>
#include <vector>

#include "ricci/mesh/triangle_mesh.hpp"

namespace ricci::detail {

struct EdgeTable {
  // Side 3f + k of face f runs from faces[f][k] to faces[f][(k + 1) % 3].
  std::vector<std::array<int, 2>> edges;  // (lo, hi) with lo < hi, sorted
  std::vector<int> offsets;               // sides of edge e: sides[offsets[e] .. offsets[e + 1])
  std::vector<int> sides;
  std::vector<int> side_edge;  // edge of each side; -1 for skipped faces

  int num_edges() const { return static_cast<int>(edges.size()); }
  int num_sides(int e) const { return offsets[e + 1] - offsets[e]; }
  std::span<const int> sides_of(int e) const {
    return {sides.data() + offsets[e], static_cast<std::size_t>(num_sides(e))};
  }
};

// Faces with an index outside [0, num_vertices) or a repeated vertex are skipped.
EdgeTable build_edge_table(int num_vertices, std::span<const Triangle> faces);

inline int side_tail(std::span<const Triangle> faces, int side) {
  return faces[side / 3][side % 3];
}

// True if face f is usable at all: indices in range and three distinct vertices.
inline bool face_is_proper(const Triangle& t, int num_vertices) {
  for (int v : t)
    if (v < 0 || v >= num_vertices) return false;
  return t[0] != t[1] && t[1] != t[2] && t[0] != t[2];
}

// Disjoint-set forest with path halving, for components.
class UnionFind {
 public:
  explicit UnionFind(int n) : parent_(n) {
    for (int i = 0; i < n; ++i) parent_[i] = i;
  }
  int find(int x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<int> parent_;
};

}  // namespace ricci::detail

namespace ricci::detail {

// Consistent orientation by breadth-first search over the edges with exactly two sides.
// flip[f] says whether face f must be reversed to agree with the smallest face of its component
// (components here: connected through such edges). orientable[c] is false where a cycle of faces
// forces a face to be both flipped and kept (a Moebius band); component[f] is the face's
// component, -1 for skipped faces.
struct Orientation {
  std::vector<char> flip;
  std::vector<int> component;
  std::vector<char> orientable;
};
Orientation orient_consistently(std::span<const Triangle> faces, const EdgeTable& table);

}  // namespace ricci::detail

namespace ricci::detail {

// The fans around each vertex: corner 3f + k (at faces[f][k]) and the corners of the faces that
// share an edge with f at that vertex (through any edge with two or more sides) get one root.
// A vertex with corners of more than one root is non-manifold. Returns the root per corner
// (-1 for skipped faces).
std::vector<int> corner_fans(std::span<const Triangle> faces, const EdgeTable& table);

}  // namespace ricci::detail
