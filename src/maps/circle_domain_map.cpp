#include "ricci/maps/circle_domain_map.hpp"

#include <fmt/format.h>

#include <chrono>

#include "map_common.hpp"
#include "ricci/error.hpp"
#include "ricci/geometry/edge_lengths.hpp"

namespace ricci {

CircleDomainMap map_to_circle_domain(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                                     const CircleDomainOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  int components = 0;
  mesh.vertex_components(&components);
  const auto topo = mesh.component_topology();
  if (components != 1 || topo[0].genus != 0 || topo[0].boundaries < 2)
    throw TopologyError(fmt::format(
        "map_to_circle_domain: needs one component of genus 0 with at least two boundary loops, "
        "got {} component(s), the first of genus {} with {} boundary loops",
        components, topo[0].genus, topo[0].boundaries));
  const EdgeData<double> lengths = edge_lengths(mesh, positions);
  const std::vector<BoundaryLoop> loops = mesh.boundary_loops();
  CircleDomainMap map;
  map.target = "circle-domain";
  if (options.outer >= 0) {
    map.outer_loop = -1;
    for (std::size_t k = 0; k < loops.size(); ++k)
      if (std::find(loops[k].vertices.begin(), loops[k].vertices.end(), Vertex(options.outer)) !=
          loops[k].vertices.end())
        map.outer_loop = static_cast<int>(k);
    if (map.outer_loop < 0)
      throw InvalidInput(fmt::format(
          "map_to_circle_domain: vertex {} (outer) is not on the boundary", options.outer));
  } else {
    double longest = -1;
    for (std::size_t k = 0; k < loops.size(); ++k) {
      double len = 0;
      for (Halfedge h : loops[k].halfedges) len += lengths[SurfaceMesh::edge(h)];
      if (len > longest) {
        longest = len;
        map.outer_loop = static_cast<int>(k);
      }
    }
  }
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
