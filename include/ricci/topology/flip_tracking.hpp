// The edges of a triangulation followed through a sequence of intrinsic edge flips, as curves on
// the surface (up to isotopy fixing the vertices).
//
// After the flips (the Delaunay surgery of the flow), an input edge is no edge of the
// triangulation any more but a path crossing some of its edges, and where the input faces go in a
// layout of the flipped triangulation depends on those paths: an input face spanning a thin
// handle has its vertices in different places depending on which side of the handle its edges
// run. Each path is kept as the sequence of crossed halfedges. Flipping edge e of the quad
//     faces F1 = (i, j, k), F2 = (j, i, l),  boundary j -> k -> i -> l -> j,
// changes only the runs of paths through F1 and F2. Such a run enters and leaves the quad through
// a side or at a vertex; the new diagonal (k, l) separates A = {side ki, side il, vertex i} from
// B = {side lj, side jk, vertex j} (k and l are on it), so the new run crosses it once, from
// F1' = (l, k, i) into F2' = (k, l, j) or back, exactly when one end is in A and the other in B,
// and otherwise stays in the one new face holding both ends; a run from k to l becomes the new
// edge, and the old edge (i, j) itself becomes a run from i to j across (k, l). This is the
// normal-coordinate bookkeeping of intrinsic triangulations (Gillespie, Sharp, Crane, "Integer
// coordinates for intrinsic geometry processing", 2021) with explicit crossing sequences.
#pragma once

#include <optional>
#include <vector>

#include "ricci/mesh/surface_mesh.hpp"

namespace ricci {

struct TrackedEdge {
  Vertex from, to;                  // tail and tip of halfedge(e) of the input
  std::vector<Halfedge> crossings;  // crossed in order, each from face(h) into face(twin(h))
  Halfedge start, end;              // with crossings: the halfedges of the first and the last
                                    // face whose tails are the corners the path leaves and
                                    // reaches (a vertex can have two corners in one face)
  Halfedge along;                   // without: the halfedge from -> to it runs on
};

// One path per input edge after `flips` (edge indices, applied in order by SurfaceMesh::flip to
// a copy of `input`); *flipped receives the flipped triangulation when given. nullopt when a
// flip is not possible or its quad has a repeated side (the bookkeeping assumes four distinct
// sides).
std::optional<std::vector<TrackedEdge>> track_edges(const SurfaceMesh& input,
                                                    const std::vector<int>& flips,
                                                    SurfaceMesh* flipped = nullptr);

}  // namespace ricci
