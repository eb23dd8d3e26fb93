// Internal: the steps every canonical map shares (the flow with its fallback to flips, the
// bookkeeping of the result, the straight drawing of the input faces and its distortion).
#pragma once

#include <functional>
#include <span>
#include <string>
#include <vector>

#include "ricci/maps/annulus_map.hpp"
#include "ricci/maps/conformal_map.hpp"

namespace ricci::maps_detail {

struct FlowRun {
  FlowResult result;
  bool used_flips = false;
  int discarded_iterations = 0;  // Newton steps of a failed attempt on the input triangulation
  double discarded_seconds = 0;  // and its seconds, factorizations and Krylov iterations
  int discarded_factorizations = 0, discarded_krylov = 0;
};

// A map's flow in two attempts: `flow(fo)` on the input triangulation (no flips; at most 30
// steps, giving up after `stall_steps` consecutive steps accepted below `stall_step_length`,
// where flips are allowed), then, if that fails and flips are allowed (or at once when
// use_flips), with Ptolemy flips. `base` holds the rest of the options (tolerance, iterations,
// progress, start, what to keep); `phase` prefixes the progress phases ("exact, no flips",
// "Delaunay flips"). The failed attempt's result is let go before the second runs; its counts
// are in the FlowRun.
FlowRun flow_with_flip_fallback(const std::function<FlowResult(const FlowOptions&)>& flow,
                                FlowOptions base, const MapOptions& options, bool use_flips,
                                int stall_steps, double stall_step_length,
                                const std::string& phase = "");

// Vertex scaling in E2 to `targets`, on the input triangulation first (at most 30 steps when a
// fallback exists), then with Ptolemy flips if that fails and flips are allowed (or at once when
// use_flips).
// The first attempt gives up after two consecutive steps accepted below stall_step_length
// (FlowOptions::stall_steps): over the shared meshes, every flow that ends with flips crawled
// from its first steps, and none of those converging without them took two such steps in a row.
// (Four steps below 1/64 before: camelhead's map 0.36 -> 0.27 s, the same result.)
// `lengths` are the caller's, kept through both attempts.
FlowRun flat_flow(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                  const CurvatureTargets& targets, const MapOptions& options, bool use_flips,
                  const std::vector<double>& initial_u, double stall_step_length = 1.0 / 8);

// The same, with `lengths()` making the input lengths for each attempt, which then consumes them
// (ricci_flow's rvalue overload): none is kept beside the factorization for the retry, 12 bytes
// per face less at the flow's peak. The result is flat_flow(mesh, lengths(), ...)'s.
FlowRun flat_flow(const SurfaceMesh& mesh, const std::function<EdgeData<double>()>& lengths,
                  const CurvatureTargets& targets, const MapOptions& options, bool use_flips,
                  const std::vector<double>& initial_u, double stall_step_length = 1.0 / 8);

// A maker for the overload above: `first` at the first call (moved out, which empties it), the
// edge lengths of `positions` again after that.
std::function<EdgeData<double>()> lengths_once(EdgeData<double>& first, const SurfaceMesh& mesh,
                                               std::span<const Vec3> positions);

// Throws TopologyError, prefixed by `who`, unless the mesh is one component of the given genus
// with between min_boundaries and max_boundaries boundary loops; `what` names the shape wanted.
void require_topology(const SurfaceMesh& mesh, int genus, int min_boundaries, int max_boundaries,
                      const char* what, const char* who);

// The boundary loop that goes to the unit circle: the one containing `outer_vertex`, or when that
// is -1 the longest in `lengths`. Throws InvalidInput if outer_vertex is on no loop.
int choose_outer_loop(const std::vector<BoundaryLoop>& loops, const EdgeData<double>& lengths,
                      int outer_vertex, const char* who);

// Harmonic measure of the boundary seen from interior vertex `center`: the flux of the discrete
// Green's function (cotan Laplacian of `lengths`, zero on the boundary, unit source at center)
// through each boundary vertex; it sums to 1 and is, up to 2 pi, the arc length of the vertex's
// share of the unit circle under the disk map sending center to 0. Empty if the Laplacian is not
// positive definite on the interior (obtuse cotan weights can make it so).
std::vector<double> harmonic_measure(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                                     int center);

// map_to_annulus without its last step (finish): the vertex images only, for the punctured disk
// map, which draws and measures the faces of the whole disk itself.
// cut: optionally, the vertices of a path from the inner loop to the outer one (touching each
// loop only at its end) along edges of `mesh`, to cut the flat cylinder open along instead of
// searching a shortest path (the disk map has one from its choice of centre). Used when the
// flow flipped no edge; otherwise, or when it is no such path, the search runs.
AnnulusMap annulus_vertex_images(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                                 const AnnulusMapOptions& options,
                                 const std::vector<int>& cut = {});

// Copies status, errors, steps and flips of a flow into the map.
void take_flow(ConformalMap& map, const FlowRun& run);

// Distortion of the input faces (mesh with positions) drawn at corner_uv (3 per face).
Distortion input_distortion(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                            std::span<const Vec2> corner_uv);

// Corner images of the input faces from map.vertex_uv, and their distortion.
void finish(ConformalMap& map, const SurfaceMesh& mesh, std::span<const Vec3> positions);

// A flat metric whose boundary loops are polygons inscribed in circles, by alternating a flow
// (warm-started) with setting each boundary vertex's target to sign * (theta_prev + theta_next)/2,
// theta_e = 2 asin(l_e / 2 R_k) with sum over the loop = 2 pi (Anderson-accelerated), until the
// targets move less than options.tolerance. sign[k] = +1 for the outer loop (the surface inside
// its circle), -1 for holes. Flow results accumulate into `map` (status, message, steps, flips,
// outer_iterations); on success the layout, and each loop's circle, are returned.
struct RoundBoundaries {
  std::vector<Vec2> layout;  // vertex positions of the final flat metric
  std::vector<Vec2> center;  // per loop, in the layout
  std::vector<double> radius;
  FlowRun flow;  // the last flow (its triangulation, lengths and whether flips were used)
};
RoundBoundaries round_boundaries(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                                 const std::vector<BoundaryLoop>& loops,
                                 const std::vector<int>& sign, const MapOptions& options,
                                 int max_outer_iterations, const char* who, ConformalMap& map);

}  // namespace ricci::maps_detail
