// Conformal map of a topological annulus onto the canonical annulus {r <= |z| <= 1}
// (Gu, Zeng, Luo, Yau, "Numerical computation of surface conformal mappings", 2011, section on
// annuli; DESIGN.md section 4): the flat metric with Kbar = 0 at every vertex (interior and
// boundary: both boundaries become closed geodesics) makes the annulus a flat cylinder. Sliced
// along a shortest path between the boundaries it develops into a strip between two parallel
// lines, its two sides related by a translation T. Rotated so that T = i |T| with the outer
// boundary on Re z = 0, the strip maps by w = exp(2 pi z / |T|) onto the annulus; the inner
// radius is r = exp(-2 pi h / |T|) with h the width of the strip, and the conformal module is
// log(1/r) / (2 pi) = h / |T|.
#pragma once

#include "ricci/maps/conformal_map.hpp"

namespace ricci {

struct AnnulusMapOptions : MapOptions {
  // A vertex on the boundary that goes to the unit circle; -1: the longer boundary (input metric).
  int outer = -1;
};

struct AnnulusMap : ConformalMap {
  double inner_radius = 0;
  int outer_loop = 0;  // index into SurfaceMesh::boundary_loops() of the boundary on |z| = 1
};

// Precondition: a topological annulus (one component, genus 0, two boundary loops); throws
// TopologyError otherwise, InvalidInput for an `outer` vertex not on the boundary.
AnnulusMap map_to_annulus(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                          const AnnulusMapOptions& options = {});

}  // namespace ricci
