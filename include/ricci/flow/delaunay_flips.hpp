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
//
// Circle-packing schemes (some eps != 0) in E2, H2 and S2 use power-Delaunay flips (Gu et al.,
// "Discrete surface Ricci flow", the talk in the seeds; Glickenstein 2005): the weight of edge ij,
// w_ij = sum over its two faces of h/l (h: signed distance from the face's power centre to the
// edge; -w_ij is the Hessian's off-diagonal entry), must be >= 0. A negative edge whose two
// triangles form a convex quad is flipped isometrically: the new edge kl gets the length of the
// other diagonal of the unfolded quad (the cosine law of the geometry at i with the angle a + b of
// the two triangles there), and eta_kl from that length (eta_from_length), so the metric and the
// curvatures do not change. These flips need a valid metric. Vertex scaling in S2 has no flips
// (no Penner coordinates there); its flow starts from the Delaunay triangulation of the E2 flow.
#pragma once

#include <vector>

#include "ricci/flow/conformal_structure.hpp"

namespace ricci {

// True when make_delaunay() / make_power_delaunay() can flip edges of this structure.
bool supports_delaunay_flips(const ConformalStructure& cs);
bool supports_power_delaunay_flips(const ConformalStructure& cs);

struct FlipResult {
  int flips = 0;
  bool complete = true;  // false if max_flips was reached before every edge was Delaunay
};

// Flips non-Delaunay interior edges of `mesh` until none is left, updating cs.eta of every
// flipped edge. O(flips + E) with a work queue. The flipped edges are appended to *log in order
// when it is given (SurfaceMesh::flip of them, in that order, repeats the surgery).
FlipResult make_delaunay(SurfaceMesh& mesh, ConformalStructure& cs, const VertexData<double>& u,
                         int max_flips, std::vector<int>* log = nullptr);

// True when make_delaunay() would flip nothing (or cannot flip this structure): the line search
// then evaluates a trial step on the current triangulation instead of a flipped copy. O(E),
// edges in parallel.
bool is_delaunay(const SurfaceMesh& mesh, const ConformalStructure& cs,
                 const VertexData<double>& u);

// Isometric power-Delaunay flips of a valid circle-packing metric, updating cs.eta of the
// flipped edges; edges whose quad is not convex stay (complete is then still true: nothing more
// can be done by flips). O(flips + E).
FlipResult make_power_delaunay(SurfaceMesh& mesh, ConformalStructure& cs,
                               const VertexData<double>& u, int max_flips,
                               std::vector<int>* log = nullptr);

}  // namespace ricci
