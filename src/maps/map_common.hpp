// Internal: the steps every canonical map shares (the flow with its fallback to flips, the
// bookkeeping of the result, the straight drawing of the input faces and its distortion).
#pragma once

#include <span>
#include <vector>

#include "ricci/maps/conformal_map.hpp"

namespace ricci::maps_detail {

struct FlowRun {
  FlowResult result;
  bool used_flips = false;
};

// Vertex scaling in E2 to `targets`, on the input triangulation first (at most 30 steps when a
// fallback exists), then with Ptolemy flips if that fails and flips are allowed (or at once when
// use_flips).
FlowRun flat_flow(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                  const CurvatureTargets& targets, const MapOptions& options, bool use_flips,
                  const std::vector<double>& initial_u);

// Copies status, errors, steps and flips of a flow into the map.
void take_flow(ConformalMap& map, const FlowRun& run);

// Corner images of the input faces from map.vertex_uv, and their distortion.
void finish(ConformalMap& map, const SurfaceMesh& mesh, std::span<const Vec3> positions);

}  // namespace ricci::maps_detail
