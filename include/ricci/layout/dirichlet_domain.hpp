// A compact fundamental domain of a closed hyperbolic surface: a discrete Dirichlet domain
// about a centre vertex c, and the faces of another triangulation of the same vertices placed in
// it.
//
// The domain. With d_c the shortest-path distance from c over the edges (under `lengths`), the
// disk grows like a wavefront: among the faces next to it, the one with the smallest
// d_c(u) + d_c(v) + d_c(w) joins it (across the edge of least index among those of its sides
// that touch the disk then). The faces
// thus cross to the disk from the side of the centre, the edges never crossed (the cut) lie where
// wavefronts from two sides meet - the cut locus of c, the boundary of its Dirichlet domain
//     D = { z : d(z, 0) <= d(z, g(0)) for every deck transformation g }
// (Beardon, "The geometry of discrete groups", section 9.4) - and every face is laid out near its
// lift nearest 0, where the disk model has precision to spare. (A tree-cotree cut instead is a
// union of loops through one vertex: its disk is long and thin, and at genus 24 (adis16480) its
// far end came within 1e-11 of the unit circle.)
//
// The side pairings. For a cut edge e with faces f and g, both laid out, the isometry
//     A_e = F_f(e) F_g(e)^-1,      F = frame() of hyperbolic_layout.hpp,
// carries g's copy of e onto f's, so A_e(D) is the tile across e from f; the distinct A_e (edges
// of one side of D share one) with their inverses are D's side pairings, which generate the
// group.
//
// Placing another triangulation (the input mesh, when the metric was computed on a Delaunay-
// flipped one): its faces are placed one by one in wavefront order (nearest 0 first), each from
// an edge of a placed neighbour, its third vertex at that vertex's lift nearest the edge (the
// least sum of hyperbolic distances to both ends) among its copies in D and their images under
// the side pairings.
#pragma once

#include <vector>

#include "ricci/layout/hyperbolic_layout.hpp"
#include "ricci/mesh/surface_mesh.hpp"
#include "ricci/topology/flip_tracking.hpp"
#include "ricci/topology/shortest_paths.hpp"

namespace ricci {

struct DirichletDomain {
  HyperbolicLayout layout;       // the triangulation laid out with the centre at 0
  EdgeData<char> cut;            // 1 on the edges of the cut (the domain's boundary sides)
  std::vector<Mobius> pairings;  // the distinct side pairings A_e, with their inverses (not the
                                 // identity of cut edges that only fence off a vertex)
  double min_gap = 1;            // the least 1 - |z| over the corners
};

// Precondition: one closed connected surface whose faces are valid hyperbolic triangles under
// `lengths`. Throws InvalidInput for a wrong number of lengths, an invalid face, a centre that
// is no vertex with faces, or a layout that reaches the unit circle. O(F log F).
// `from_centre`, where given, is shortest_paths(mesh, lengths, {centre}) made already (by
// homology_basis about the same root): it is used instead of running Dijkstra again. Throws
// InvalidInput where it does not fit (sizes, or the centre not at distance 0).
DirichletDomain dirichlet_domain(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                                 Vertex centre, const ShortestPaths* from_centre = nullptr);

// A drawing of `other` on the surface, in local frames: vertex v's frame is an isometry of the
// disk with v's conformal image at 0, and v is drawn at offset[v] in it (0: at its image).
struct DomainPlacement {
  std::vector<Vec2> corner_uv;               // 3 per face of `other`, Poincare disk
  std::vector<std::complex<double>> offset;  // per vertex
  std::vector<Mobius> edge_frame;    // per halfedge of `other`: its tip's frame in its tail's
  std::vector<Mobius> corner_frame;  // per corner: its vertex's frame in the domain, so that
                                     // corner_uv = corner_frame(offset of its vertex)
  int open_faces = 0;  // place_tracked: faces whose three edge frames do not compose to the
                       // identity (to 1e-6 of their size): paths that went wrong
};

// The faces of `other`, a closed triangulation of the same vertices as the domain's, placed in
// it. Precondition: same vertex count, every vertex of `other` has faces in the domain's mesh.
// Throws InvalidInput otherwise.
DomainPlacement place_in_domain(const DirichletDomain& domain, const SurfaceMesh& domain_mesh,
                                const SurfaceMesh& other);

// The same with the faces of `other` located exactly: `paths` (one per edge of `other`, from
// topology/flip_tracking.hpp) say which faces of the domain's mesh each of its edges crosses, and
// developing along them gives the lift of its tip next to its tail. Nearest lifts can be wrong
// where faces are larger than the injectivity radius (CAD needles spanning thin handles). The
// faces are placed in the same wavefront order, and every face's three edge frames are checked to
// compose to the identity (open_faces). Throws InvalidInput for a wrong number of paths, a path
// halfedge out of range, or a vertex with faces in `other` but none in the domain's mesh.
// Each path is developed face by face (hyperbolic_layout.hpp's develop_path, under the
// domain mesh's `lengths`), not through the side pairings: a path winding about a thin handle
// crosses the cut back and forth, and a product of pairings of size e^15 loses all precision.
DomainPlacement place_tracked(const DirichletDomain& domain, const SurfaceMesh& domain_mesh,
                              const EdgeData<double>& lengths, const SurfaceMesh& other,
                              const std::vector<TrackedEdge>& paths);

}  // namespace ricci
