// Conformal maps of topological disks: onto the unit disk, and of quadrilaterals onto rectangles
// (Gu, Zeng, Luo, Yau, "Numerical computation of surface conformal mappings", 2011; DESIGN.md
// section 4).
//
// Rectangle: with four boundary corners a, b, c, d (counter-clockwise along the boundary), the flat
// metric with Kbar = pi/2 at the corners and 0 at every other vertex has straight sides and right
// corners: a rectangle. It is laid out and moved by a similarity so that a -> 0, b -> 1; then
// c -> 1 + i h, d -> i h and the conformal module is h.
//
// Disk, two methods.
// punctured_annulus (default; Gu and Yau's "punch a hole"): without the open star of the centre
// vertex the surface is an annulus; its map onto {r <= |z| <= 1} (annulus_map.hpp: a flat
// cylinder with straight boundaries, Kbar = 0 everywhere, one flow with fixed targets, then the
// exponential map) sends the outer boundary onto the unit circle and the centre's link onto the
// circle |z| = r; the centre goes to 0 and a rotation sends the chosen boundary vertex to 1. Only
// the centre's star faces are not discretely conformal (they are drawn from 0 to the link).
// When the star touches the boundary, the inscribed-polygon method is used instead.
// inscribed_polygon (every face discretely conformal): the boundary of a flat metric is a polygon
// inscribed in a circle when the curvature at each boundary vertex (the turning angle) is half the
// sum of the central angles of its two edges, theta_e = 2 asin(l_e / 2R), with R fixed by
// sum theta_e = 2 pi. Starting from equal turning angles, the map alternates a flow to these
// targets with updating them from the new boundary lengths (warm-started, Anderson-accelerated)
// until they agree to the tolerance; the laid-out polygon is scaled into the unit circle and a
// Mobius transformation of the disk (which keeps the discrete conformal class: it preserves length
// cross ratios) sends the centre vertex to 0 and rotates the chosen boundary vertex to 1. About
// ten flows instead of one: 3-4 times slower.
#pragma once

#include "ricci/maps/conformal_map.hpp"

namespace ricci {

enum class DiskMethod { punctured_annulus, inscribed_polygon };

struct DiskMapOptions : MapOptions {
  DiskMethod method = DiskMethod::punctured_annulus;
  int center = -1;  // vertex mapped to 0; -1: a vertex farthest from the boundary (none when
                    // every vertex is on the boundary: the inscribed method, circle centred at 0)
  int boundary_vertex = -1;  // boundary vertex mapped to 1; -1: the first of the boundary loop
  int max_outer_iterations = 100;
};

// Precondition: `mesh` (with `positions`, which give the input metric) is a topological disk.
// Throws TopologyError otherwise and InvalidInput for a center on the boundary or a
// boundary_vertex that is not on it.
ConformalMap map_to_disk(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                         const DiskMapOptions& options = {});

// Precondition: a topological disk and four distinct boundary vertices in counter-clockwise
// boundary order (the order of SurfaceMesh::boundary_loops, surface on the left); throws
// TopologyError / InvalidInput naming what is wrong. Sets `modulus` = h.
ConformalMap map_to_rectangle(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                              const std::array<int, 4>& corners, const MapOptions& options = {});

}  // namespace ricci
