// Repair of the defects that have an unambiguous fix, in this order (each step can expose the
// next): weld vertices at bit-identical positions; drop faces that repeat a vertex or have zero
// area (ValidationReport's criterion); drop duplicate faces (same vertex set, keep the first);
// split non-manifold vertices (each extra fan of faces gets its own copy of the vertex); reorient
// each orientable component consistently (keeping the orientation of the majority of its faces);
// drop unreferenced vertices. Non-manifold edges and non-orientable components have no
// unambiguous fix: they are left and listed in `remaining`.
#pragma once

#include <string>
#include <vector>

#include "ricci/mesh/triangle_mesh.hpp"

namespace ricci {

struct RepairOptions {
  bool weld_duplicates = true;  // off for meshes cut open on purpose (seams duplicated)
  bool remove_degenerate_faces = true;
  bool remove_duplicate_faces = true;
  bool split_nonmanifold_vertices = true;
  bool reorient = true;
  bool remove_unreferenced = true;
};

struct RepairResult {
  TriangleMesh mesh;
  // Output vertex of each input vertex (-1 if dropped; a split vertex maps to its first fan's
  // copy), and input face of each output face (orientation may differ: see flipped_faces).
  std::vector<int> vertex_map, face_origin;
  int welded_vertices = 0, removed_degenerate_faces = 0, removed_duplicate_faces = 0;
  int split_vertices = 0, added_vertices = 0, flipped_faces = 0, removed_unreferenced = 0;
  std::vector<std::string> changes;    // one line per step that changed something
  std::vector<std::string> remaining;  // defects left (ValidationReport::describe of the result)
};

// Never throws on a broken mesh; faces with out-of-range indices are dropped (and counted among
// the degenerate ones). O(F log F).
RepairResult repair_mesh(const TriangleMesh& mesh, const RepairOptions& options = {});

}  // namespace ricci
