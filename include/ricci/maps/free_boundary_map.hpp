// The free-boundary conformal flattening of a topological disk: the flat metric conformal to the
// input that keeps the length of every boundary edge (Springborn, Schroeder, Pinkall, "Conformal
// equivalence of triangle meshes", 2008, section 4; Luo's vertex scaling, DESIGN.md section 2).
//
// Vertex scaling l~_ij = exp((u_i + u_j) / 2) l_ij with
//     Kbar_i = 0 at every interior vertex,   u_i = 0 at every boundary vertex,
// one convex Newton flow (flow/ricci_flow.hpp; its energy is strictly convex in the interior u).
// The boundary's turning angles come out of the flow instead of being prescribed. The smooth
// analogue is the conformal factor u with Delta_g u = K_g inside and u = 0 on the boundary, the
// Green's potential of the curvature. On a nearly developable surface (the shared maze: walls and
// floor, curvature only along the wall edges) u stays small, where the Riemann map onto the unit
// disk has a conformal factor decaying exponentially along long corridors; so this is the map
// `ricci map --to auto` falls back to when the disk map crowds beyond double precision. It is no
// cure for every shape: on a deep cup (a cylinder of height H capped) u changes by about H and
// the cap shrinks like e^-H here too (reported as crowding).
//
// The metric is laid out in the plane (layout/flat_layout.hpp), in the input's length units,
// translated so that the image's area centroid is at 0. On the input triangulation the layout is
// locally injective (every face positively oriented; after Delaunay flips the straight drawing
// may invert faces, reported as flipped_faces) but, the boundary being free, it may overlap
// itself globally; a
// locally injective map of a disk is globally injective exactly when its boundary polygon is
// simple, so the map checks the boundary for crossings (boundary_self_crossing) and reports the
// first pair found.
#pragma once

#include <array>
#include <optional>
#include <span>

#include "ricci/maps/conformal_map.hpp"

namespace ricci {

struct FreeBoundaryMap : ConformalMap {
  // Two boundary edges of the image that cross, as vertex pairs {a, b, c, d} (edge a-b crosses
  // edge c-d), when the image overlaps itself; empty when the boundary polygon is simple.
  std::optional<std::array<int, 4>> overlap;
  bool overlap_checked = true;  // false: the crossing test ran out of work (boundary_self_crossing)
  double boundary_length = 0;  // of the image (equal to the input's: u = 0 there)
  double area = 0;             // of the image
};

// Precondition: `mesh` (with `positions`) is a topological disk. Throws TopologyError otherwise.
FreeBoundaryMap map_free_boundary(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                                  const MapOptions& options = {});

// Whether the closed polygon p_0 p_1 ... p_{n-1} (edge k joins p_k and p_{k+1 mod n}) is simple:
// a pair of non-adjacent edges that meet (touching included), or none. A quadtree descent puts
// each edge in the quadrants its segment meets (boxes widened by 1e-12 of the diameter) and tests
// the pairs of boxes with at most 16 edges (or at depth 24); it stops at the first pair found.
// Work is O(n log n) for boundaries whose edges are short against their distance to the other
// edges, and never more than max_work segment tests and bucketing steps: beyond that `checked`
// is false (no pair found, none excluded). Throws InvalidInput for a non-finite vertex.
struct SelfCrossing {
  bool checked = true;
  std::optional<std::array<int, 2>> edges;  // i < j
};
SelfCrossing boundary_self_crossing(std::span<const Vec2> polygon,
                                    long long max_work = 200'000'000);

}  // namespace ricci
