#include "ricci/maps/cone_map.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include "map_common.hpp"
#include "ricci/error.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/layout/flat_layout.hpp"
#include "ricci/topology/homology.hpp"
#include "ricci/topology/shortest_paths.hpp"

namespace ricci {
namespace {

constexpr double two_pi = 2 * std::numbers::pi;

// Adds to `cut` shortest paths joining each cone to the vertices already on it (or, when nothing
// is yet, the first cone is the seed).
void join_cones(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                const std::vector<Cone>& cones, std::vector<Vertex> on_cut, EdgeData<char>& cut) {
  std::vector<char> in(static_cast<std::size_t>(mesh.num_vertices()), 0);
  for (Vertex v : on_cut) in[v.idx] = 1;
  for (const Cone& c : cones) {
    if (in[c.vertex]) continue;
    if (on_cut.empty()) {
      on_cut.push_back(Vertex(c.vertex));
      in[c.vertex] = 1;
      continue;
    }
    std::vector<char> stop(static_cast<std::size_t>(mesh.num_vertices()), 0);
    stop[c.vertex] = 1;
    const ShortestPaths sp = shortest_paths(mesh, lengths, on_cut, stop);
    for (Halfedge h : path_to(mesh, sp, Vertex(c.vertex))) {
      cut[SurfaceMesh::edge(h)] = 1;
      const Vertex w = mesh.tip(h);
      if (!in[w.idx]) {
        in[w.idx] = 1;
        on_cut.push_back(w);
      }
    }
  }
}

}  // namespace

std::vector<Cone> read_cones(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IOError(fmt::format("{}: cannot open the cone file", path));
  std::vector<Cone> cones;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream ss(line);
    Cone c;
    std::string extra;
    if (!(ss >> c.vertex)) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      throw FormatError(fmt::format("{}:{}: expected 'vertex angle'", path, number));
    }
    if (!(ss >> c.angle) || (ss >> extra))
      throw FormatError(fmt::format("{}:{}: expected 'vertex angle' (radians)", path, number));
    cones.push_back(c);
  }
  return cones;
}

ConeMap map_with_cones(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                       const std::vector<Cone>& cones, const MapOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  int components = 0;
  mesh.vertex_components(&components);
  const auto topo = mesh.component_topology();
  if (components != 1)
    throw TopologyError(fmt::format("map_with_cones: needs one component, got {}", components));
  const int boundaries = topo[0].boundaries;
  if (boundaries > 1 || (boundaries == 1 && topo[0].genus != 0))
    throw TopologyError(fmt::format(
        "map_with_cones: supports closed surfaces and disks; got genus {} with {} boundary loops",
        topo[0].genus, boundaries));
  std::set<int> seen;
  double cone_sum = 0;
  for (const Cone& c : cones) {
    if (c.vertex < 0 || c.vertex >= mesh.num_vertices() || mesh.is_isolated(Vertex(c.vertex)))
      throw InvalidInput(fmt::format("map_with_cones: cone vertex {} is not a vertex with faces",
                                     c.vertex));
    if (mesh.is_boundary(Vertex(c.vertex)))
      throw InvalidInput(
          fmt::format("map_with_cones: cone vertex {} is on the boundary", c.vertex));
    if (!(c.angle > 0) || !std::isfinite(c.angle))
      throw InvalidInput(fmt::format("map_with_cones: cone angle {} at vertex {} is not positive",
                                     c.angle, c.vertex));
    if (!seen.insert(c.vertex).second)
      throw InvalidInput(fmt::format("map_with_cones: vertex {} is listed twice", c.vertex));
    cone_sum += two_pi - c.angle;
  }
  const double chi = two_pi * mesh.euler_characteristic();
  if (boundaries == 0 && std::abs(cone_sum - chi) > 1e-9 * (1 + std::abs(chi)))
    throw InvalidInput(fmt::format(
        "map_with_cones: Gauss-Bonnet: the cones' curvatures sum(2 pi - angle) = {:.12g} but a "
        "closed surface of Euler characteristic {} needs 2 pi chi = {:.12g}",
        cone_sum, mesh.euler_characteristic(), chi));

  CurvatureTargets targets = flat_targets(mesh, false);
  if (boundaries == 1) {
    const std::vector<BoundaryLoop> loops = mesh.boundary_loops();
    const double each = (chi - cone_sum) / static_cast<double>(loops[0].vertices.size());
    for (Vertex v : loops[0].vertices) targets.curvature[v] = each;
  }
  for (const Cone& c : cones) targets.curvature[Vertex(c.vertex)] = two_pi - c.angle;
  ConeMap map;
  map.target = "cones";
  map.outer_iterations = 1;
  const maps_detail::FlowRun run = maps_detail::flat_flow(
      mesh, [&] { return edge_lengths(mesh, positions); }, targets, options, false, {});
  maps_detail::take_flow(map, run);
  if (map.status != FlowStatus::converged) {
    map.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return map;
  }
  // Cut graph on the flow's triangulation, under the flat metric.
  const SurfaceMesh& tri = run.result.triangulation;
  const EdgeData<double>& flat = run.result.lengths;
  EdgeData<char> cut(static_cast<std::size_t>(tri.num_edges()), 0);
  std::vector<Vertex> on_cut;
  if (boundaries == 0 && topo[0].genus > 0) {
    const HomologyBasis basis = homology_basis(tri, flat, cones.empty() ? -1 : cones[0].vertex);
    cut = basis.cut;
    for (Edge e : tri.edges())
      if (cut[e])
        for (Vertex v : {tri.tail(SurfaceMesh::halfedge(e)), tri.tip(SurfaceMesh::halfedge(e))})
          on_cut.push_back(v);
  } else if (boundaries == 1) {
    for (Vertex v : tri.vertices())
      if (tri.is_boundary(v)) on_cut.push_back(v);
  }
  join_cones(tri, flat, cones, on_cut, cut);
  const FlatLayout lay = layout_flat(tri, flat, cut);
  // Laid-out angle sums at the cones: the corner angles of the laid-out triangles.
  for (const Cone& c : cones) {
    double sum = 0;
    tri.for_each_outgoing(Vertex(c.vertex), [&](Halfedge h) {
      if (tri.is_boundary(h)) return;
      const Vec2 o = lay.corner[tri.corner(h)];
      const Vec2 a = lay.corner[tri.corner(tri.next(h))] - o;
      const Vec2 b = lay.corner[tri.corner(tri.prev(h))] - o;
      sum += std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
    });
    map.laid_out.push_back(sum);
    map.max_cone_error = std::max(map.max_cone_error, std::abs(sum - c.angle));
  }
  if (!run.used_flips) {
    map.cut = cut;
    map.corner_uv.resize(3 * static_cast<std::size_t>(mesh.num_faces()));
    map.vertex_uv = lay.vertex.raw();
    for (Face f : mesh.faces())
      for (int k = 0; k < 3; ++k)
        map.corner_uv[3 * static_cast<std::size_t>(f.idx) + static_cast<std::size_t>(k)] =
            lay.corner[Corner(3 * f.idx + k)];
    map.distortion = maps_detail::input_distortion(mesh, positions, map.corner_uv);
  } else {
    map.message = fmt::format(
        "the flat metric needed {} Delaunay flips; UVs on the input triangulation are not "
        "computed for cone metrics yet (the layout of the flipped triangulation is)",
        map.flips);
  }
  map.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return map;
}

}  // namespace ricci
