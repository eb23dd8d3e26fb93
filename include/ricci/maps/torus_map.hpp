// Conformal map of a closed genus-1 surface onto a flat torus C / (Z w1 + Z w2), and its
// conformal invariant, the modulus tau (Gu, Yau, "Computing conformal structures of surfaces",
// 2002; Jin, Kim, Luo, Gu, "Discrete surface Ricci flow", 2008; DESIGN.md section 4).
//
// 1. Vertex scaling flow in E2 to Kbar = 0 at every vertex (the input triangulation first, then
//    Ptolemy flips): a flat metric, unique up to scale since sum K = 2 pi chi = 0.
// 2. Developing it over a dual spanning tree puts every face's corners in one frame. A flat torus
//    has trivial linear holonomy, so the edge vectors omega(h) = p(tip h) - p(tail h), read in the
//    frame of face(h), agree on both sides of every edge: omega is a closed C-valued 1-form (the
//    holomorphic differential dz).
// 3. Periods: w_k = sum of omega over the halfedges of the homology loop gamma_k
//    (topology/homology.hpp on the flow's triangulation). They generate the lattice of deck
//    translations. tau = w2 / w1, with w2 negated if needed so that Im tau > 0.
// 4. tau_reduced: the basis is moved by SL(2, Z) until tau lies in the standard fundamental domain
//    |Re tau| <= 1/2, |tau| >= 1 (T: w2 -= round(Re tau) w1; S: (w1, w2) -> (w2, -w1)); the
//    reduced w1, w2 are `deck` below. tau_reduced does not depend on the homology basis.
// 5. Fundamental domain: the input mesh is cut along its own shortest homology cut graph (input
//    lengths) and its faces are placed in breadth-first order across uncut edges, each vertex at
//    the lift of its developed image (by a lattice vector) nearest the face's placed corners.
//    The UVs are z / w1 (reduced), so the lattice of the UV plane is Z + Z tau_reduced.
#pragma once

#include <complex>

#include "ricci/maps/circle_domain_map.hpp"
#include "ricci/maps/conformal_map.hpp"

namespace ricci {

struct TorusMap : ConformalMap {
  std::complex<double> period1, period2;  // of the homology loops, flat metric of the input's area
  std::complex<double> tau, tau_reduced;
  // The reduced lattice basis in UV coordinates: 1 and tau_reduced.
  std::complex<double> deck1 = 1, deck2;
  // Per corner (3 per face): the lattice offset (m, n) of the corner's lift, so corners with equal
  // vertex and offset share one image; used to weld the fundamental domain.
  std::vector<std::array<int, 2>> corner_offset;
  // With holes: each boundary loop is a round circle of the flat torus (UV units; its centre in
  // the fundamental domain), and its vertices developed along it.
  std::vector<Circle> holes;
  std::vector<std::vector<Vec2>> hole_points;
};

// Holes (genus 1 with boundaries): the flow also rounds every boundary loop (a polygon inscribed
// in a circle, as for circle domains), the homology loops are those of the torus with the holes
// capped (kept off the caps), and each hole is reported as a circle of the flat torus.
// Precondition: one component of genus 1; throws TopologyError otherwise.
TorusMap map_to_torus(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                      const MapOptions& options = {});

// tau moved into |Re| <= 1/2, |tau| >= 1, Im > 0 by SL(2, Z) (Im tau must be positive).
std::complex<double> reduce_modulus(std::complex<double> tau);

}  // namespace ricci
