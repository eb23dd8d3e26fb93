#include "ricci/maps/circle_domain_map.hpp"

#include <fmt/format.h>

#include <chrono>
#include <limits>

#include "map_common.hpp"
#include "ricci/error.hpp"
#include "ricci/geometry/edge_lengths.hpp"

namespace ricci {

CircleDomainMap map_to_circle_domain(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                                     const CircleDomainOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  maps_detail::require_topology(mesh, 0, 2, std::numeric_limits<int>::max(),
                              "genus 0 with at least two boundary loops", "map_to_circle_domain");
  const EdgeData<double> lengths = edge_lengths(mesh, positions);
  const std::vector<BoundaryLoop> loops = mesh.boundary_loops();
  CircleDomainMap map;
  map.target = "circle-domain";
  map.outer_loop =
      maps_detail::choose_outer_loop(loops, lengths, options.outer, "map_to_circle_domain");
  std::vector<int> sign(loops.size(), -1);
  sign[static_cast<std::size_t>(map.outer_loop)] = 1;
  const maps_detail::RoundBoundaries round =
      maps_detail::round_boundaries(mesh, lengths, loops, sign, options,
                                    options.max_outer_iterations, "map_to_circle_domain", map);
  if (map.status == FlowStatus::converged) {
    const Vec2 c = round.center[static_cast<std::size_t>(map.outer_loop)];
    const double R = round.radius[static_cast<std::size_t>(map.outer_loop)];
    map.vertex_uv.assign(static_cast<std::size_t>(mesh.num_vertices()), Vec2::Zero());
    for (Vertex v : mesh.vertices())
      if (!mesh.is_isolated(v)) map.vertex_uv[v.idx] = (round.layout[v.idx] - c) / R;
    for (std::size_t k = 0; k < loops.size(); ++k)
      if (static_cast<int>(k) != map.outer_loop)
        map.circles.push_back(
            {(round.center[k] - c) / R, round.radius[k] / R, static_cast<int>(k)});
    maps_detail::finish(map, mesh, positions);
  }
  map.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return map;
}

}  // namespace ricci
