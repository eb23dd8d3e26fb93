// Delaunay surgery during the flow: intrinsic edge flips that keep the triangulation Delaunay for
// the current metric, while the flow stays in one discrete conformal class.
//
// Vertex scaling (Yamabe, eps = 0 at both ends of every edge involved) in E2 and H2 uses Penner
// coordinates (Gu-Luo-Sun-Wu, "Discrete uniformization theorem for polyhedral surfaces I/II",
// J. Diff. Geom. 2018; Springborn 2019): with lambda-lengths L = l (E2) or L = sinh(l/2) (H2),
// the flipped edge kl of the quad (i, l, j, k) gets
//     L_kl L_ij = L_il L_jk + L_lj L_ki            (Ptolemy)
// and its eta follows from L_kl and the current u (Q = L^2 = 2 eta e^(u_k + u_l)). In E2 the
// flip criterion (a^2 + b^2 - e^2)/(ab) + (c^2 + d^2 - e^2)/(cd) < 0 (2 cos of the opposite angles
// summed, for valid triangles) is defined for any positive lengths, so flipping also repairs
// triangle-inequality violations. In H2 an edge is flipped when the angles opposite it sum to
// more than the four angles beside it (the hyperbolic empty-circle condition; valid triangles).
// Circle-packing schemes keep their triangulation here (power-Delaunay flips are not
// implemented yet).
#pragma once

#include "ricci/flow/conformal_structure.hpp"

namespace ricci {

// True when make_delaunay() can flip edges of this structure.
bool supports_delaunay_flips(const ConformalStructure& cs);

struct FlipResult {
  int flips = 0;
  bool complete = true;  // false if max_flips was reached before every edge was Delaunay
};

// Flips non-Delaunay interior edges of `mesh` until none is left, updating cs.eta of every
// flipped edge. O(flips + E) with a work queue.
FlipResult make_delaunay(SurfaceMesh& mesh, ConformalStructure& cs, const VertexData<double>& u,
                         int max_flips);

}  // namespace ricci
