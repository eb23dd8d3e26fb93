// Validation of a face-vertex mesh: every defect that stops or misleads the algorithms, with the
// offending elements, so that messages can name them and `ricci repair` can fix what has an
// unambiguous fix. validate_mesh works on any input, however broken (it builds no halfedge
// structure); manifold_mesh, for the front ends, builds the halfedge mesh of valid input.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "ricci/mesh/surface_mesh.hpp"
#include "ricci/mesh/triangle_mesh.hpp"

namespace ricci {

struct ValidationReport {
  // Defects that stop algorithms needing an oriented manifold (require_manifold throws on them):
  std::vector<int> invalid_faces;                     // an index outside [0, vertices)
  std::vector<int> repeated_vertex_faces;             // a face that uses one vertex twice
  std::vector<std::array<int, 2>> nonmanifold_edges;  // vertex pairs shared by more than 2 faces
  std::vector<int> nonmanifold_vertices;              // faces around them form several fans
  std::vector<std::array<int, 2>> misoriented_edges;  // two faces traverse the edge the same way
  std::vector<int> degenerate_faces;                  // zero area up to rounding (see below)
  // Reported, but algorithms work through them:
  std::vector<int> duplicate_faces;     // same vertex set as an earlier face
  std::vector<int> duplicate_vertices;  // same position, bit for bit, as an earlier vertex
  std::vector<int> unreferenced_vertices;
  int components = 0;      // connected through shared vertices; unreferenced vertices excluded
  bool orientable = true;  // every component can be oriented consistently

  // A combinatorial 2-manifold with boundary: every index in range, no face repeating a vertex,
  // every edge in at most two faces, one fan of faces around every vertex. Orientation and
  // areas are not considered.
  bool is_manifold() const;
  // A manifold whose faces are consistently oriented and have positive area: what SurfaceMesh
  // and the algorithms need.
  bool is_oriented_manifold() const;
  // One line per defect found, naming counts and up to 10 elements; empty when none.
  std::vector<std::string> describe() const;
};

// A face counts as degenerate when |(b - a) x (c - a)| <= 16 eps l_max^2 (eps = machine epsilon,
// l_max its longest edge): zero area up to the rounding of the cross product, i.e. its smallest
// angle is below about 4e-15 rad. Slivers above that are valid input; the flow handles them.
// O(F log F) time, O(V + F) memory.
ValidationReport validate_mesh(const TriangleMesh& mesh);

// Throws TopologyError, prefixed by `algorithm`, naming each defect that makes the mesh unusable
// for algorithms that need an oriented manifold with non-degenerate faces, with up to 10 element
// indices each, and pointing to `ricci repair` for the fixable ones. Does nothing when
// report.is_oriented_manifold().
void require_manifold(const ValidationReport& report, std::string_view algorithm);

// The faces that validate_mesh reports as degenerate (ascending; faces with an index out of
// range or a repeated vertex are skipped). In parallel.
std::vector<int> degenerate_faces(const TriangleMesh& mesh);

// The halfedge mesh of `mesh` if it is an oriented manifold with non-degenerate faces; otherwise
// throws require_manifold's TopologyError (prefixed by `algorithm`, naming every defect). The
// same outcome as require_manifold(validate_mesh(mesh), algorithm) followed by SurfaceMesh(mesh),
// at less cost for valid input: the SurfaceMesh constructor checks the manifold and orientation
// conditions itself, so the full validation (its own edge table, fans, orientation search and
// duplicate sorts) runs only to name the defects once the construction or the area test refuses.
SurfaceMesh manifold_mesh(const TriangleMesh& mesh, std::string_view algorithm);

}  // namespace ricci
