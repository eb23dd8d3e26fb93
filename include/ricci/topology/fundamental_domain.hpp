// Slicing a closed surface along a cut graph into its fundamental domain, the boundary pairing of
// that domain, and algebraic intersection numbers of closed edge paths.
//
// Slicing (the "cut open" surface of Gu and Yau, "Global conformal surface parameterization",
// 2003): every face is kept with its index; a vertex v is split into one copy per wedge of faces
// around v between consecutive cut edges (one copy when no cut edge meets v). Cut along the cut
// graph of a homology basis (topology/homology.hpp), the result is a topological disk whose
// boundary walks each cut edge twice, once in each direction: the pairing `partner` matches the
// two sides of every cut edge, and the deck transformation that carries one side onto the other
// is the boundary pairing of the fundamental domain.
//
// Algebraic intersection (the cup product in homology, Farb and Margalit, "A primer on mapping
// class groups", section 1.2.3): the closed path alpha is pushed off itself to its left. At every
// vertex v where alpha arrives along h_in and leaves along h_out, the pushed curve alpha' sweeps
// clockwise through the wedge of halfedges leaving v strictly between h_out and twin(h_in) in
// counterclockwise order (all of them but h_out when the path turns back, h_out = twin(h_in)),
// crossing each from its left to its right. alpha' never meets a vertex, so
//     c_alpha(x) = #(alpha' crosses x left to right) - #(right to left)
// is a 1-cocycle (zero around every face), and
//     alpha . beta = sum over the halfedges x of beta of c_alpha(x)
// depends only on the homology classes of alpha and beta, is antisymmetric, and is +1 for the
// x axis followed by the y axis of the oriented plane. A canonical basis has
// a_i . b_j = delta_ij and a_i . a_j = b_i . b_j = 0.
#pragma once

#include <vector>

#include "ricci/mesh/surface_mesh.hpp"
#include "ricci/topology/homology.hpp"
#include "ricci/topology/surface_word.hpp"

namespace ricci {

struct FundamentalDomain {
  SurfaceMesh disk;                    // face f of the disk is face f of the surface
  std::vector<int> original_vertex;    // disk vertex -> surface vertex
  std::vector<Halfedge> boundary;      // the disk's boundary halfedges, in order (domain on the left)
  std::vector<int> partner;            // boundary[k] and boundary[partner[k]] are the two sides of one cut edge
  std::vector<Edge> original_edge;     // the surface edge of boundary[k]
};

// Precondition: `cut` marks edges of a closed surface whose removal leaves the faces connected
// (for the cut graph of a homology basis, the result is a disk). Throws InvalidInput for a cut of
// the wrong size, TopologyError if the surface has boundary.
FundamentalDomain slice_along(const SurfaceMesh& mesh, const EdgeData<char>& cut);

// The closed halfedge path of a word in the basis's loops (+(i + 1): loop i, -(i + 1): loop i
// reversed), e.g. a canonical a_i or b_i of canonical_basis(boundary_word(mesh, basis)).
std::vector<Halfedge> word_path(const HomologyBasis& basis, const Word& word);

// alpha . beta for closed halfedge paths (each a cycle: tip(last) = tail(first)) on a closed
// surface. Throws InvalidInput for an empty or open path.
int intersection_number(const SurfaceMesh& mesh, const std::vector<Halfedge>& alpha,
                        const std::vector<Halfedge>& beta);

}  // namespace ricci
