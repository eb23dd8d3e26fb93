// Isometric embedding in the Poincare disk of a hyperbolic (H2) metric given by edge lengths on a
// triangulation, possibly cut: triangles are developed across the uncut edges of a breadth-first
// dual spanning tree rooted at a central face (the middle of the dual tree's longest path, so
// developed points stay far from the ideal boundary, where the disk model loses precision).
//
// Each triangle's third vertex c, from a known oriented edge (a, b), is placed in the frame
//     F_{a,b}(z) = T_a(e^{i theta} z),   T_a(z) = (z + a) / (1 + conj(a) z),
//     theta = arg T_a^{-1}(b),
// which maps 0 to a and the positive real axis to the geodesic ray from a through b, at
//     c = F_{a,b}(tanh(l_ac / 2) e^{i alpha}),
// alpha the angle at a (hyperbolic cosine law, geometry/triangle.hpp) and tanh(d / 2) the
// Euclidean radius of the hyperbolic distance d from 0. The frame is recomputed from the two
// placed points for every triangle, so errors do not compound through stored transformations.
// F_{a,b} is also returned as an SU(1,1) matrix for the side pairings of a cut (frame()).
#pragma once

#include <Eigen/Core>
#include <complex>
#include <optional>
#include <vector>

#include "ricci/mesh/surface_mesh.hpp"

namespace ricci {

// An orientation-preserving isometry of the Poincare disk z -> (p z + q) / (conj(q) z + conj(p)),
// as the SU(1,1) matrix [[p, q], [conj(q), conj(p)]] (|p|^2 - |q|^2 = 1).
using Mobius = Eigen::Matrix2cd;
// The same in long double, for products of many isometries (holonomies, group relations).
using MobiusL = Eigen::Matrix<std::complex<long double>, 2, 2>;

std::complex<double> act(const Mobius& m, std::complex<double> z);
std::complex<long double> act(const MobiusL& m, std::complex<long double> z);  // NaN at a pole

// The inverse of a matrix of determinant 1, [[d, -b], [-c, a]] (exact: no division).
template <class M>
M inverse_det1(const M& m) {
  M r;
  r << m(1, 1), -m(0, 1), -m(1, 0), m(0, 0);
  return r;
}

// The hyperbolic distance between two points of the Poincare disk,
// 2 atanh(|z - w| / |1 - conj(z) w|).
double hyperbolic_distance(std::complex<double> z, std::complex<double> w);

// Whether a and b (determinant 1) are the same isometry, +-1 alike: entries within
// tolerance x max(1, largest entry of a).
bool same_isometry(const Mobius& a, const Mobius& b, double tolerance = 1e-7);

// F_{a,b}: 0 -> a, the positive real axis -> the geodesic ray from a through b (a != b, |a|,
// |b| < 1).
Mobius frame(std::complex<double> a, std::complex<double> b);

struct HyperbolicLayout {
  CornerData<Vec2> corner;  // Poincare-disk position of corner 3f + k
  VertexData<Vec2> vertex;  // of each vertex's first placed corner; (0, 0) without faces
  double max_mismatch = 0;  // largest disagreement of two corners joined across an uncut edge
  int components = 0;
  int root_face = 0;
};

// Precondition: one connected surface whose faces are valid hyperbolic triangles. Throws
// InvalidInput for a wrong number of lengths or an invalid face (naming it). O(F).
// root: when valid, the layout starts from face(root) with tail(root) at 0 and tip(root) on the
// positive real axis (the frame of holonomy() for base = tail(root) = the vertex whose
// mesh.halfedge is root), instead of from the central face.
HyperbolicLayout layout_hyperbolic(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                                   const EdgeData<char>& cut = {}, Halfedge root = Halfedge());

// Holonomy of a closed halfedge path based at vertex `base` (its first halfedge leaves base, its
// last returns there): the faces just left of the path are developed one after the other (at each
// vertex turning clockwise from the incoming edge to the outgoing one; at the base, from and back
// to the face of mesh.halfedge(base)), starting from the frame of that face with its corner at
// base in 0; the result is the isometry carrying the first copy of that face onto the last.
// Loops compose: holonomy(l1 l2) = holonomy(l1) holonomy(l2). Throws InvalidInput if a face on
// the way is no hyperbolic triangle.
// Computed in long double.
MobiusL holonomy(const SurfaceMesh& mesh, const EdgeData<double>& lengths, Vertex base,
                 const std::vector<Halfedge>& loop);
// The same from lengths in long double (a metric polished beyond double precision,
// flow/polish_metric.hpp).
MobiusL holonomy(const SurfaceMesh& mesh, const EdgeData<long double>& lengths, Vertex base,
                 const std::vector<Halfedge>& loop);

// A path from tail(from_ref) to tail(to_ref) developed face by face: turning about tail(from_ref)
// from face(from_ref) to face(start) (clockwise, as holonomy() does), crossing `crossings` in
// order (each from face(h) into face(twin(h))), arriving in face(end), and turning about
// tail(end) = tail(to_ref) to face(to_ref). The result maps the placement of face(to_ref) with
// its tail at 0 and its tip on the positive real axis to the developed copy seen in the same
// placement of face(from_ref): where the path's far end sits in the frame of its near end. In
// long double. Throws InvalidInput if a face on the way is no hyperbolic triangle or the
// crossings are no walk.
MobiusL develop_path(const SurfaceMesh& mesh, const EdgeData<double>& lengths, Halfedge from_ref,
                     Halfedge start, const std::vector<Halfedge>& crossings, Halfedge end,
                     Halfedge to_ref);

// The deck transformation nearest `approx`, developed along a geodesic: the faces that the
// geodesic from the centroid c of face(mesh.halfedge(base)) (holonomy()'s frame) to approx(c)
// crosses are developed one after the other, and the result carries the first copy of that face
// onto the last, like holonomy(). The frames grow only as fast as the distance covered, so this
// is well conditioned where a long word in other generators is not. nullopt when the walk ends in
// another face (approx is no deck transformation) or crosses more than max_faces faces.
std::optional<MobiusL> develop_deck_transformation(const SurfaceMesh& mesh,
                                                  const EdgeData<long double>& lengths,
                                                  Vertex base, const MobiusL& approx,
                                                  int max_faces = 1000000);

}  // namespace ricci
