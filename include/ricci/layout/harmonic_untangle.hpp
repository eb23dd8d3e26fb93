// Unfolding a drawing of a triangulation on a closed hyperbolic surface by a harmonic map in its
// homotopy class (Colin de Verdiere, "Comment rendre geodesique une triangulation d'une surface?",
// L'Enseignement Mathematique 37, 1991): for symmetric positive edge weights w, the map that
// places each vertex at the weighted hyperbolic barycentre of its neighbours,
//     sum_j w_ij log_{x_i}(x_j) = 0      (log: the tangent vector of the geodesic to x_j),
// with edges drawn as geodesics, minimises sum w_ij d(x_i, x_j)^2 in the homotopy class, and is
// an embedding: no face is folded. The mean value weights used here are positive but not
// symmetric (w_ij != w_ji), so the theorem guides rather than guarantees; the result is checked
// (flipped_after).
//
// Used when the conformal metric was computed on a Delaunay-flipped triangulation: the input
// faces drawn between the images of their vertices may then fold. The weights are the mean value
// weights (Floater 2003) of the conformal drawing, measured in the tangent plane at each vertex
//     w_ij = (tan(alpha / 2) + tan(beta / 2)) / d(x_i, x_j),
// alpha and beta the unsigned angles at x_i of the two faces on edge ij between the geodesics
// to their other vertices. They are positive, and a vertex whose star is a valid star in its
// tangent plane is already at their barycentre, so the drawing stays where it is not folded.
// Vertices are moved by Gauss-Seidel sweeps x_i <- exp_{x_i}(sum_j w_ij log(x_j) / sum_j w_ij)
// until no face is folded (checked every 10 sweeps) or no vertex moves by more than `tolerance`
// (hyperbolic distance) in a sweep, or max_sweeps.
//
// Everything is computed in the vertices' local frames (layout/dirichlet_domain.hpp's
// DomainPlacement): x_i is vertex i's offset in its frame, the edge (i, j) joins it to
// E_ij(x_j), E_ij the frame of j in i's, which carries the homotopy class of the edge; the
// frames of an edge seen from its two ends must be inverse (checked). Local frames keep the
// matrices as small as the edges are long.
#pragma once

#include "ricci/layout/dirichlet_domain.hpp"
#include "ricci/mesh/surface_mesh.hpp"

namespace ricci {

struct HarmonicUntangleResult {
  int flipped_before = 0;        // faces with signed area <= 0 in the placement
  int flipped_after = 0;
  int moved_vertices = 0;        // moved by more than 1e-6 (hyperbolic distance)
  double max_move = 0;           // the largest move of a vertex
  int sweeps = 0;
  int inconsistent_edges = 0;    // edges whose two faces see different lifts: nothing is moved
};

// Moves placement.offset and corner_uv in place. Precondition: placement of `mesh` by
// place_in_domain or place_tracked. Throws InvalidInput for wrong sizes.
HarmonicUntangleResult harmonic_untangle(const SurfaceMesh& mesh, DomainPlacement& placement,
                                         int max_sweeps = 20000, double tolerance = 1e-10);

// The straight drawing in the Poincare disk: a face that is a positive geodesic triangle can still
// come out inverted when drawn with straight sides (a long thin face whose sides bow). Around each
// such face the faces within 2k steps of it (k = 1, 2, 4, ..., 32) are drawn in the disk as that
// face is placed
// (lifted to the disk: faces placed next to the faces they are reached from, a vertex met in
// two places, where the region wraps around a handle, held in both) and untangled there by convex combinations with the region's boundary pinned
// (layout/untangle.hpp). A repair is kept when it lowers the number of inverted faces of the
// whole drawing and inverts no more geodesic triangles (Klein model) than there were. Moves placement.offset and corner_uv in place; returns the vertices moved.
int untangle_straight(const SurfaceMesh& mesh, DomainPlacement& placement);

// What is left inverted in the straight drawing, by penalties: each vertex within 2 rings of an
// inverted face (the region grows as new inversions appear) is moved, in turn, down the gradient
// of sum over its faces of ((t_f - area_f)_+ / t_f)^2 (straight signed areas in the disk; t_f =
// 1e-4 times the square of the longest straight side for an inverted face, the smaller of that
// and half its area for the others) with a backtracking line search, sweep after sweep until no
// face is inverted or max_sweeps. The straight drawing is the contract (DESIGN.md section 5), so
// this may invert faces as geodesic triangles to get there (adis16480: 35 straight inversions to
// 0, 0 geodesic ones to 7). Returns the vertices moved.
int unfold_straight(const SurfaceMesh& mesh, DomainPlacement& placement, int max_sweeps = 2000);

}  // namespace ricci
