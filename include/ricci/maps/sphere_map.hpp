// Conformal map of a closed genus-0 surface onto the unit sphere (DESIGN.md section 4), Mobius-
// normalised so that the area-weighted centroid of the image is the origin.
//
// Discrete conformality. Under vertex scaling the spherical length formula (DESIGN.md section 3,
// eps = 0) reads sin(l_ij / 2) = sqrt(2 eta_ij) e^((u_i + u_j) / 2) against the Euclidean
// l_ij = sqrt(2 eta_ij) e^((u_i + u_j) / 2): the chords 2 sin(l_ij / 2) of a spherical
// vertex-scaling metric are a vertex scaling of the Euclidean one (Luo, "Combinatorial Yamabe flow
// on surfaces", 2004; Bobenko, Pinkall, Springborn, "Discrete conformal maps and ideal hyperbolic
// polyhedra", Geom. Topol. 2015). So a spherical metric of curvature 0 at every vertex, conformal
// to the input, laid out on the unit sphere (layout/sphere_layout.hpp), gives vertex images whose
// chordal polyhedron is discretely conformal to the input mesh. It exists, after Delaunay flips,
// and is unique up to the Mobius transformations of the sphere: every polyhedral sphere is
// discretely conformally equivalent to a convex polyhedron inscribed in the sphere (Springborn,
// "Ideal hyperbolic polyhedra and discrete uniformization", Discrete Comput. Geom. 2020, the
// genus-0 case of Gu, Luo, Sun, Wu, "A discrete uniformization theorem for polyhedral surfaces",
// J. Differential Geom. 2018). A convex polyhedron inscribed in a sphere is therefore its own
// discrete uniformization: it maps onto its radial projection, with K = s1 / s2 = 1 on every
// face.
//
// Methods. Both give the same image where the input triangulation carries the exact solution
// (unique up to Mobius; tested to 1e-8 after normalisation); punctured_plane is the default
// because it needs one E2 flow where spherical_flow needs an E2 and an S2 one (amo.off, 180k
// faces: 1.2 s against 2.7 s; the 1.69M-face spot: see bench_flow).
// spherical_flow: vertex-scaling Ricci flow in S2 to Kbar = 0 at every vertex
// (flat_targets of a closed mesh) on the input triangulation, no flips anywhere. It starts from
// the E2 uniformization (Kbar = 2 pi chi / |V|, as ricci_flow's spherical start) converted
// through chords: arcs 2 asin(s l / 2), s making the area about 4 pi, so that the start is in the
// input's discrete conformal class (taking the scaled lengths as arcs, as initial_lengths does,
// would leave it by about l^3 / 24 per edge). Where it converges every input face is exactly a
// chord triangle of the image, a valid spherical triangle, so none points inward. A flow blocked
// by the triangle inequality on this triangulation crawls at ever shorter steps: steps shorter
// than 1/64 hand over to the punctured plane, with Ptolemy flips at once (without flips when they
// are not allowed).
// punctured_plane (Gillespie, Springborn, Crane, "Discrete conformal equivalence of polyhedral
// surfaces", ACM Trans. Graph. 2021, the sphere via a vertex at infinity): a pole vertex p goes
// to the north pole N. Stereographic projection from N is a vertex scaling of chords,
// |x_i - x_j| = 2 |z_i - z_j| / sqrt((1 + |z_i|^2)(1 + |z_j|^2)), |N - x_i| = 2 / sqrt(1 +
// |z_i|^2), so the planar images z of the other vertices are a flat metric on the mesh without
// the star of p, conformal to the input, in which e^(u_a / 2) l_pa is the same for every vertex a
// of p's link: fixed u_a = -2 log l_pa on that boundary, Kbar = 0 inside, one E2 flow (a convex
// Dirichlet problem) on the input triangulation - given up for flips once four steps in a row are
// shorter than 1/4, the crawl of a flow blocked by the triangle inequality - or with Ptolemy flips
// (maps_detail::flat_flow).
// Laid out, scaled into the unit circle and lifted by inverse stereographic projection; the star
// of p becomes the faces around N. With flips, the planar Delaunay triangulation lifts to
// faces of the convex hull of the image (empty circles stay empty), Springborn's convex
// inscribed polyhedron, wherever the link comes out convex.
// With flips the input faces are drawn as chords between the vertex images, and a few may point
// inward. Each is repaired in a gnomonic chart of its neighbourhood (central projection onto the
// tangent plane, where chords are segments and a chord triangle's orientation is the planar one)
// by layout/untangle.hpp with the neighbourhood's boundary pinned (untangled_vertices).
//
// Mobius normalisation (center_mobius below): the image carries the area measure of the input,
// each vertex the weight m_i = (1/3) sum of the input areas of its faces. The Mobius transformation
// making its centroid c = sum m_i x_i / sum m_i zero is unique up to rotation (the conformal
// barycenter, Douady and Earle, Acta Math. 1986) as long as no vertex holds half the weight. It is
// found by Newton's method on the ball (Baden, Crane, Kazhdan, "Mobius registration", Comput.
// Graph. Forum 2018, Algorithm 1; BFF's sphere centering): the hyperbolic translation
//     T_a(x) = (1 - |a|^2) (x - a) / |x - a|^2 - a,   which sends a to 0 and keeps |x| = 1,
// moves the centroid by -D a + O(|a|^2), D = 2 (I - sum m_i x_i x_i^T / sum m_i), so
// a = D^-1 c (capped at |a| = 1/2) and repeat until |c| < centering_tolerance. The weights are
// the input's areas because the image's own areas cannot normalise: spherical triangles that
// tile the sphere have centroid 0 whatever the Mobius transformation.
//
// Output. The image is finally rotated so that the north pole is the centre of the largest image
// face and that face's first vertex has azimuth 0 (a deterministic rotation, so equal inputs give
// equal images), and vertex_uv is the stereographic projection from the north pole,
// uv = (x, -y) / (1 - z) (y reversed so that uv keeps the orientation seen from outside): finite,
// no vertex being near the pole. It is a chart for texture coordinates, not a drawing of the map:
// the largest face covers the outside of its uv triangle, and the few faces near it whose
// circumcircle contains the pole come out reversed in uv too. corner_uv repeats vertex_uv per
// corner. Distortion (DESIGN.md section 5) is measured on the chordal triangles, each laid flat in
// its own plane; a chordal triangle is flipped when its normal points inward
// (normal . centroid <= 0). crowded_faces: image chords shorter than 1e-10 of the diameter.
#pragma once

#include <span>

#include "ricci/maps/conformal_map.hpp"

namespace ricci {

enum class SphereMethod { spherical_flow, punctured_plane };
const char* to_string(SphereMethod m);

struct SphereMapOptions : MapOptions {
  SphereMethod method = SphereMethod::punctured_plane;
  // punctured_plane: the vertex sent to the north pole before normalisation; -1: the vertex whose
  // star's smallest input angle and its link edges' smallest Delaunay margin (pi minus the two
  // angles across the edge) are, the lesser of the two, largest (sphere_map.cpp, default_pole).
  // Where a given pole's flow does not converge, the default one is tried next, with flips as
  // allowed (SphereMap::requested_pole).
  int pole = -1;
  double centering_tolerance = 1e-12;  // on |centroid|
  int max_centering_iterations = 100;
};

struct SphereMap : ConformalMap {
  std::vector<Vec3> vertex_sphere;  // image of each input vertex on the unit sphere ((0, 0, 0) for
                                    // unreferenced ones)
  Vec3 centroid = Vec3::Zero();     // sum m_i x_i / sum m_i after normalisation
  int centering_iterations = 0;
  SphereMethod method = SphereMethod::spherical_flow;  // the method that produced the image
  int pole = -1;                                       // punctured_plane: the vertex at infinity
  // punctured_plane: the flow started from the inversion about the pole (false: from the input
  // metric, the inversion spoiling some face; sphere_map.cpp, inverted_lengths)
  bool inverted_start = false;
  // punctured_plane: the caller's SphereMapOptions::pole where its flow did not converge and the
  // default pole was taken instead (`pole` is then that one); -1 otherwise.
  int requested_pole = -1;
  // max_mismatch of the final metric's layout (SphereLayout on the unit sphere; punctured_plane:
  // FlatLayout scaled with the link into the unit circle): its rounding and curvature error.
  double layout_mismatch = 0;
};

struct MobiusCentering {
  Vec3 centroid = Vec3::Zero();  // weighted centroid after the last transformation
  int iterations = 0;            // transformations applied
  bool converged = false;        // |centroid| < tolerance
};

// Applies to `points` (on the unit sphere, updated in place) the Mobius transformation that makes
// their weighted centroid the origin, by the Newton iteration above. Throws InvalidInput for
// sizes that differ, negative or non-finite weights, or a zero total. O(n) per iteration;
// converges quadratically, in a handful of iterations from any start where no point holds half
// the weight.
MobiusCentering center_mobius(std::span<Vec3> points, std::span<const double> weights,
                              double tolerance = 1e-12, int max_iterations = 100);

// Precondition: `mesh` (with `positions`, which give the input metric) is one closed component of
// genus 0 (unreferenced vertices allowed: they map to (0, 0, 0)). Throws TopologyError otherwise,
// InvalidInput for a `pole` that is not a vertex with faces. A flow or centering that does not
// converge is a status (max_iterations for the centering, with a message). Cost: the Newton
// steps of the punctured plane's E2 flow (spherical_flow: of an E2 and an S2 flow, the S2 ones by
// MINRES, see ricci_flow.hpp), O(F) for the layout, a few O(V) centering iterations.
SphereMap map_to_sphere(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                        const SphereMapOptions& options = {});

// The same map, with `mesh` lent to it: the punctured-plane method takes the mesh apart while its
// flow runs (the punctured mesh and the pole's star hold its faces), so that its connectivity
// (45 bytes per face) is not beside the flow's factorization, and builds it again before
// returning, also when an exception leaves early (unless memory runs out then: it stays empty).
// It comes back handle for handle; a mesh that is not as constructed (SurfaceMesh::as_constructed)
// is not taken apart. While the flow runs the mesh is empty: options.progress must not read it.
// Costs one construction of the mesh (0.3 s at 1.7M faces). The result is that of map_to_sphere.
SphereMap map_to_sphere_lent(SurfaceMesh& mesh, std::span<const Vec3> positions,
                             const SphereMapOptions& options = {});

}  // namespace ricci
