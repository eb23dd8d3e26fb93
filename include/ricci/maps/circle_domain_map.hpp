// Conformal map of a genus-0 surface with n >= 2 boundaries onto a circle domain: the unit disk
// minus n - 1 round disks (Koebe's theorem; DESIGN.md section 4). Computed as a flow with
// time-varying boundary curvature: every boundary loop is driven to a polygon inscribed in a
// circle (map_common's round_boundaries, the same iteration as the disk map, with the turning
// angles of the holes negative), the flat metric is laid out, and the outer circle is scaled onto
// the unit circle. The circles' centres and radii are the conformal invariants (up to the Mobius
// transformations of the disk).
#pragma once

#include "ricci/maps/conformal_map.hpp"

namespace ricci {

struct CircleDomainOptions : MapOptions {
  int outer = -1;  // a vertex of the boundary that becomes the unit circle; -1: the longest loop
  int max_outer_iterations = 200;
};

struct Circle {
  Vec2 center;
  double radius = 0;
  int boundary = 0;  // index into SurfaceMesh::boundary_loops()
};

struct CircleDomainMap : ConformalMap {
  int outer_loop = 0;           // index into SurfaceMesh::boundary_loops()
  std::vector<Circle> circles;  // the inner boundaries, in boundary-loop order
};

// Precondition: one component of genus 0 with at least two boundary loops; throws
// TopologyError otherwise and InvalidInput for an `outer` vertex not on the boundary.
CircleDomainMap map_to_circle_domain(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                                     const CircleDomainOptions& options = {});

}  // namespace ricci
