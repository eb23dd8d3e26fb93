// Topology of a face-vertex mesh counted without assuming orientation or manifoldness: the numbers
// `ricci info` prints for any input. On an oriented manifold they equal SurfaceMesh's queries.
//
// Edges are unordered vertex pairs used by a face; boundary edges are those used by exactly one
// face; boundary loops are the connected components of the boundary edges (on a manifold, each a
// simple cycle). Components are connected through shared vertices. Per component, Euler
// characteristic chi = V - E + F and genus g = (2 - chi - b) / 2; g is a whole number for an
// orientable manifold, and a fraction flags a non-manifold input (as in
// ../shared/meshes/INDEX.tsv). For a non-orientable component, crosscaps = 2 - chi - b replaces the
// genus.
#pragma once

#include <string>
#include <vector>

#include "ricci/mesh/triangle_mesh.hpp"

namespace ricci {

struct ComponentSummary {
  int vertices = 0, edges = 0, faces = 0, boundaries = 0, euler = 0;
  bool orientable = true;
  double genus = 0;   // (2 - euler - boundaries) / 2, meaningful when orientable
  int crosscaps = 0;  // 2 - euler - boundaries when not orientable, else 0
};

struct TopologySummary {
  int vertices = 0;             // as stored
  int referenced_vertices = 0;  // used by at least one face
  int faces = 0, edges = 0, boundaries = 0, components = 0, euler = 0;
  double genus = 0;  // sum over the orientable components
  bool orientable = true;
  std::vector<ComponentSummary> per_component;  // ordered by smallest face index
  std::vector<int> boundary_lengths;            // edges per boundary loop, longest first
};

// Faces with out-of-range indices or repeated vertices are ignored. O(F log F).
TopologySummary summarize_topology(const TriangleMesh& mesh);

// One line for people: "disk", "2 components: sphere, torus", "non-orientable (1 crosscap)",
// "852 components", "genus 0.5 by the formula (not a manifold)".
std::string describe_topology(const TopologySummary& summary);

// "sphere", "disk", "annulus", "genus 0 with 3 boundaries", "torus", "closed genus 2 surface",
// "genus 1 with 1 boundary", ...
std::string topology_name(int genus, int boundaries);

}  // namespace ricci
