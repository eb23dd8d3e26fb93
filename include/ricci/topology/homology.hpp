// A basis of the first homology of a closed surface by tree-cotree decomposition (Eppstein 2003),
// with the greedy choice of Erickson and Whittlesey ("Greedy optimal homotopy and homology
// generators", SODA 2005), which makes it the shortest system of loops through the root:
//
//   T  = the shortest-path tree from the root under `lengths`;
//   each edge e = (u, v) not in T closes the loop  sigma(e) = path(root, u) + e + path(v, root),
//        of length d(u) + l(e) + d(v);
//   C  = a maximum spanning tree of the dual graph over the edges not in T, by that length
//        (Kruskal on the faces);
//   the 2g edges in neither tree are the generators: their loops sigma(e) form a basis of H1 (and
//   generate the fundamental group at the root, with one relation).
//
// Cut graph: the union of the loops' edges. Cutting along it leaves a topological disk (its dual
// complement is the tree C plus the tree branches no loop uses), the fundamental domain whose
// boundary edges come in pairs related by the deck transformations of the loops.
#pragma once

#include <vector>

#include "ricci/mesh/surface_mesh.hpp"
#include "ricci/topology/shortest_paths.hpp"

namespace ricci {

struct HomologyBasis {
  Vertex root;
  std::vector<std::vector<Halfedge>> loops;  // 2g closed halfedge paths from the root back to it
  std::vector<Edge> generators;              // the edge of each loop in neither tree
  std::vector<double> loop_lengths;
  EdgeData<char> cut;  // 1 on the edges of some loop
};

// Precondition: one connected closed surface (no boundary). Throws TopologyError otherwise and
// InvalidInput for a wrong number of lengths or a root that is not a vertex with faces.
// root = -1: the first vertex with faces. O(E log E). `tree`, where given, receives the
// shortest paths from the root that T is made of (shortest_paths(mesh, lengths, {root})), for a
// caller that needs them too (the Dirichlet domain about the same root).
HomologyBasis homology_basis(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                             int root = -1, ShortestPaths* tree = nullptr);

// The relation of the fundamental group in the basis's generators: walking once around the
// boundary of the disk cut open along the cut graph (the disk on the left), the sides that are
// generator edges, +(i + 1) where the walk runs along halfedge(generators[i]), -(i + 1) along its
// twin. Each generator appears once with each sign (4g letters).
std::vector<int> boundary_word(const SurfaceMesh& mesh, const HomologyBasis& basis);

// Sum over the loop's halfedges of a per-halfedge quantity (a 1-form: value(twin h) =
// -value(h)), e.g. the period of a closed 1-form along a loop.
template <class T, class F>
T integrate(const std::vector<Halfedge>& loop, F&& value) {
  T sum{};
  for (Halfedge h : loop) sum += value(h);
  return sum;
}

}  // namespace ricci
