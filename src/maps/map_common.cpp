#include "map_common.hpp"

#include <algorithm>

#include "ricci/geometry/edge_lengths.hpp"

namespace ricci::maps_detail {

FlowRun flat_flow(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                  const CurvatureTargets& targets, const MapOptions& options, bool use_flips,
                  const std::vector<double>& initial_u) {
  FlowOptions fo;
  fo.tolerance = options.tolerance;
  fo.max_iterations = options.max_iterations;
  fo.progress = options.progress;
  fo.initial_u = initial_u;
  FlowRun run;
  if (!use_flips) {
    // A flow that can reach its target on this triangulation does so in a few steps; one that
    // stalls at the triangle inequality is better restarted with flips than pushed on.
    fo.delaunay_flips = false;
    if (options.allow_flips) fo.max_iterations = std::min(fo.max_iterations, 30);
    run.result = ricci_flow(mesh, lengths, Geometry::euclidean, Scheme::yamabe, targets, fo);
    if (run.result.status == FlowStatus::converged || !options.allow_flips) return run;
    fo.initial_u.clear();  // the failed run's u may be far off
  }
  fo.delaunay_flips = true;
  fo.max_iterations = options.max_iterations;
  run.used_flips = true;
  run.result = ricci_flow(mesh, lengths, Geometry::euclidean, Scheme::yamabe, targets, fo);
  return run;
}

// Vertex images from the layout of the flow's final triangulation, and the input faces drawn
// straight between them.
void finish(ConformalMap& map, const SurfaceMesh& mesh, std::span<const Vec3> positions) {
  map.corner_uv.resize(3 * static_cast<std::size_t>(mesh.num_faces()));
  TriangleMesh input;
  input.positions.assign(positions.begin(), positions.begin() + mesh.num_vertices());
  input.triangles.resize(static_cast<std::size_t>(mesh.num_faces()));
  for (Face f : mesh.faces()) {
    const auto vs = mesh.face_vertices(f);
    for (int k = 0; k < 3; ++k) {
      input.triangles[f.idx][k] = vs[k].idx;
      map.corner_uv[3 * f.idx + k] = map.vertex_uv[vs[k].idx];
    }
  }
  map.distortion = measure_distortion(input, map.corner_uv);
}

void take_flow(ConformalMap& map, const FlowRun& run) {
  map.status = run.result.status;
  map.message = run.result.message;
  map.max_curvature_error = run.result.max_curvature_error;
  map.newton_iterations += run.result.newton_iterations;
  map.flips = run.result.flips;
  map.used_flips = map.used_flips || run.used_flips;
}

}  // namespace ricci::maps_detail
