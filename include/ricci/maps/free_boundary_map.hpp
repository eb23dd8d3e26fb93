// The free-boundary conformal flattening of a topological disk: the flat metric conformal to the
// input that keeps the length of every boundary edge (Springborn, Schroeder, Pinkall, "Conformal
// equivalence of triangle meshes", 2008, section 4; Luo's vertex scaling, DESIGN.md section 2).
//
// Vertex scaling l~_ij = exp((u_i + u_j) / 2) l_ij with
//     Kbar_i = 0 at every interior vertex,   u_i = 0 at every boundary vertex,
// one convex Newton flow (flow/ricci_flow.hpp; its energy is strictly convex in the interior u).
// The boundary's turning angles come out of the flow instead of being prescribed. The smooth
// analogue is the conformal factor u with Delta_g u = K_g inside and u = 0 on the boundary: u is
// bounded by the integrated curvature, so unlike the Riemann map onto the unit disk, whose
// conformal factor decays exponentially along long corridors, this map never crowds. It is the
// map `ricci map --to auto` falls back to when the disk map crowds beyond double precision.
//
// The metric is laid out in the plane (layout/flat_layout.hpp), in the input's length units,
// translated so that the image's area centroid is at 0. The layout is locally injective (every
// face positively oriented) but, the boundary being free, it may overlap itself globally; a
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
  double boundary_length = 0;  // of the image (equal to the input's: u = 0 there)
  double area = 0;             // of the image
};

// Precondition: `mesh` (with `positions`) is a topological disk. Throws TopologyError otherwise.
FreeBoundaryMap map_free_boundary(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                                  const MapOptions& options = {});

// The first pair (i, j) of non-adjacent edges of the closed polygon p_0 p_1 ... p_{n-1} that
// intersect (edge k joins p_k and p_{k+1 mod n}), touching included; nullopt if the polygon is
// simple. Edges are bucketed in a uniform grid of about n cells over the bounding box, so a
// polygon whose edges have comparable lengths is checked in O(n) expected time.
std::optional<std::array<int, 2>> boundary_self_crossing(std::span<const Vec2> polygon);

}  // namespace ricci
