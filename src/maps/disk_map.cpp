#include "ricci/maps/disk_map.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <complex>
#include <numbers>

#include "map_common.hpp"
#include "ricci/topology/shortest_paths.hpp"
#include "ricci/error.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/layout/flat_layout.hpp"
#include "ricci/maps/annulus_map.hpp"

namespace ricci {
namespace {

using maps_detail::finish;
using maps_detail::flat_flow;
using maps_detail::FlowRun;
using maps_detail::take_flow;

using Complex = std::complex<double>;
constexpr double pi = std::numbers::pi;

void require_disk(const SurfaceMesh& mesh, const char* who) {
  maps_detail::require_topology(mesh, 0, 1, 1, "a topological disk (genus 0, one boundary loop)", who);
}

std::vector<Vec2> layout_vertices(const FlowResult& r) {
  const FlatLayout layout = layout_flat(r.triangulation, r.lengths);
  return layout.vertex.raw();
}

// Multi-source Dijkstra from the boundary over the input edge lengths: the interior vertex
// farthest from the boundary, and (in `path`) the vertices of its shortest path there, without
// itself: from its star's link to the boundary, a cut for the punctured disk's annulus.
int farthest_from_boundary(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                           std::vector<int>& path) {
  std::vector<Vertex> boundary;
  for (Vertex v : mesh.vertices())
    if (mesh.is_boundary(v)) boundary.push_back(v);
  const ShortestPaths sp = shortest_paths(mesh, lengths, boundary);
  int best = -1;
  for (Vertex v : mesh.vertices())
    if (!mesh.is_isolated(v) && !mesh.is_boundary(v) &&
        (best < 0 || sp.dist[v.idx] > sp.dist[best]))
      best = v.idx;
  path.clear();
  if (best < 0) return best;
  const std::vector<Halfedge> to_best = path_to(mesh, sp, Vertex(best));  // boundary -> best
  for (auto h = to_best.rbegin(); h != to_best.rend(); ++h) path.push_back(mesh.tail(*h).idx);
  return best;
}

// A disk map that failed may have failed because it crowds: boundary arcs whose harmonic measure
// from the centre is below the resolution of double precision map to points of the unit circle,
// and their conformal factors underflow. Says so, with the count and the worst vertices.
void explain_crowding(ConformalMap& map, const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                      int center) {
  const std::vector<double> hm = maps_detail::harmonic_measure(mesh, lengths, center);
  if (hm.empty()) return;
  int boundary = 0;
  std::vector<int> crowded;
  for (Vertex v : mesh.vertices())
    if (mesh.is_boundary(v)) ++boundary;
  for (Vertex v : mesh.vertices())
    if (mesh.is_boundary(v) && !(hm[v.idx] >= 1e-13 / boundary)) crowded.push_back(v.idx);
  if (crowded.empty()) return;
  map.crowded_boundary_vertices = static_cast<int>(crowded.size());
  map.message += fmt::format(
      ". The disk map crowds: seen from the centre (vertex {}), {} of the {} boundary vertices "
      "have harmonic measure below 1e-13 of the mean (vertices {}), so their images on the unit "
      "circle coincide in double precision and their conformal factors underflow",
      center, crowded.size(), boundary, format_indices(crowded));
}

// The star of `center` removed, the rest is an annulus; its map onto {r <= |z| <= 1} (the
// outer loop on the unit circle) with `center` put at 0 is a disk map. Returns false, leaving
// `map` untouched, when the star touches the boundary (the punctured mesh is then no annulus).
// cut: a path from the star's link to the boundary, or empty (annulus_vertex_images).
bool punctured_disk_map(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                        const BoundaryLoop& loop, int center, int anchor,
                        const DiskMapOptions& options, const std::vector<int>& cut,
                        ConformalMap& map) {
  bool touches = false;
  std::vector<char> star(static_cast<std::size_t>(mesh.num_faces()), 0);
  mesh.for_each_outgoing(Vertex(center), [&](Halfedge h) {
    star[mesh.face(h).idx] = 1;
    touches = touches || mesh.is_boundary(mesh.tip(h));
  });
  if (touches) return false;
  const SurfaceMesh punctured = mesh.without_faces(star);
  std::vector<char>().swap(star);
  AnnulusMapOptions ao;
  static_cast<MapOptions&>(ao) = options;
  ao.outer = loop.vertices[0].idx;
  AnnulusMap an = maps_detail::annulus_vertex_images(punctured, positions, ao, cut);
  static_cast<ConformalMap&>(map) = std::move(an);
  map.target = "disk";
  map.modulus.reset();
  map.ear_tips.clear();
  map.untangled_vertices = 0;
  map.crowded_faces.clear();
  if (map.status != FlowStatus::converged) {
    explain_crowding(map, mesh, edge_lengths(mesh, positions), center);
    return true;
  }
  const Complex w(map.vertex_uv[anchor].x(), map.vertex_uv[anchor].y());
  const Complex rotation = std::conj(w) / std::abs(w);
  for (Vertex v : mesh.vertices()) {
    const Complex z = Complex(map.vertex_uv[v.idx].x(), map.vertex_uv[v.idx].y()) * rotation;
    map.vertex_uv[v.idx] = Vec2(z.real(), z.imag());
  }
  map.vertex_uv[center] = Vec2::Zero();
  finish(map, mesh, positions);
  return true;
}

}  // namespace

ConformalMap map_to_disk(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                         const DiskMapOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  require_disk(mesh, "map_to_disk");
  EdgeData<double> lengths = edge_lengths(mesh, positions);
  const BoundaryLoop loop = mesh.boundary_loops()[0];
  // -1 when the disk has no interior vertex (a fan, a strip): then no vertex goes to 0; the
  // inscribed polygon's circle is centred at 0 instead.
  if (options.center < -1)
    throw InvalidInput(fmt::format(
        "map_to_disk: the centre must be a vertex (or -1: chosen), not {}", options.center));
  std::vector<int> cut;
  const int center =
      options.center >= 0 ? options.center : farthest_from_boundary(mesh, lengths, cut);
  if (options.center >= 0 && (center >= mesh.num_vertices() || mesh.is_boundary(Vertex(center)) ||
                              mesh.is_isolated(Vertex(center))))
    throw InvalidInput(fmt::format(
        "map_to_disk: the centre must be an interior vertex; vertex {} is not", center));
  const int anchor = options.boundary_vertex >= 0 ? options.boundary_vertex : loop.vertices[0].idx;
  if (anchor >= mesh.num_vertices() || !mesh.is_boundary(Vertex(anchor)))
    throw InvalidInput(
        fmt::format("map_to_disk: vertex {} is not on the boundary (boundary_vertex)", anchor));

  ConformalMap map;
  ConformalMap punctured;
  // The input lengths are not kept through the punctured map's flow (12 bytes per face at its
  // peak): they are measured again if the exact method runs.
  const bool try_fast = options.method == DiskMethod::punctured_annulus && center >= 0;
  if (try_fast) lengths = EdgeData<double>();
  const bool fast = try_fast && punctured_disk_map(mesh, positions, loop, center, anchor, options,
                                                   cut, punctured);
  // The punctured map stands unless its straight drawing kept inverted faces; then the exact
  // method gets its chance and the better drawing is kept.
  if (fast && (punctured.status != FlowStatus::converged ||
               punctured.distortion.flipped_faces == 0)) {
    map = std::move(punctured);
    map.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return map;
  }
  map.target = "disk";
  if (lengths.size() == 0) lengths = edge_lengths(mesh, positions);
  const maps_detail::RoundBoundaries round = maps_detail::round_boundaries(
      mesh, lengths, {loop}, {1}, options, options.max_outer_iterations, "map_to_disk", map);
  if (map.status == FlowStatus::converged) {
    const std::vector<Vec2>& p = round.layout;
    const Vec2 c = round.center[0];
    const double R = round.radius[0];
    map.vertex_uv.assign(static_cast<std::size_t>(mesh.num_vertices()), Vec2::Zero());
    const Complex a = center < 0
                          ? Complex(0, 0)
                          : Complex((p[center].x() - c.x()) / R, (p[center].y() - c.y()) / R);
    auto mobius = [&](const Vec2& q) {
      const Complex z((q.x() - c.x()) / R, (q.y() - c.y()) / R);
      return (z - a) / (1.0 - std::conj(a) * z);
    };
    const Complex w = mobius(p[anchor]);
    const Complex rotation = std::conj(w) / std::abs(w);
    for (Vertex v : mesh.vertices()) {
      if (mesh.is_isolated(v)) continue;
      const Complex z = mobius(p[v.idx]) * rotation;
      map.vertex_uv[v.idx] = Vec2(z.real(), z.imag());
    }
    finish(map, mesh, positions);
  } else if (center >= 0) {
    explain_crowding(map, mesh, lengths, center);
  }
  if (fast && !(map.status == FlowStatus::converged &&
                map.distortion.flipped_faces < punctured.distortion.flipped_faces))
    map = std::move(punctured);
  map.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return map;
}

ConformalMap map_to_rectangle(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                              const std::array<int, 4>& corners, const MapOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  require_disk(mesh, "map_to_rectangle");
  const BoundaryLoop loop = mesh.boundary_loops()[0];
  std::array<int, 4> at{};  // position of each corner along the loop
  for (int k = 0; k < 4; ++k) {
    const auto it = std::find(loop.vertices.begin(), loop.vertices.end(), Vertex(corners[k]));
    if (corners[k] < 0 || corners[k] >= mesh.num_vertices() || it == loop.vertices.end())
      throw InvalidInput(fmt::format(
          "map_to_rectangle: corner {} (vertex {}) is not on the boundary", k, corners[k]));
    at[k] = static_cast<int>(it - loop.vertices.begin());
  }
  // Counter-clockwise order: the steps from a to b to c to d to a go once around the loop.
  const int n = static_cast<int>(loop.vertices.size());
  int turns = 0;
  for (int k = 0; k < 4; ++k) {
    const int step = (at[(k + 1) % 4] - at[k] + n) % n;
    if (step == 0)
      throw InvalidInput(fmt::format("map_to_rectangle: corners {} and {} are the same vertex {}",
                                     k, (k + 1) % 4, corners[k]));
    turns += step;
  }
  if (turns != n)
    throw InvalidInput(fmt::format(
        "map_to_rectangle: corners {},{},{},{} are not in counter-clockwise boundary order (the "
        "boundary loop, surface on the left, is {}, {}, {}, ...)",
        corners[0], corners[1], corners[2], corners[3], loop.vertices[0].idx,
        loop.vertices[1 % n].idx, loop.vertices[2 % n].idx));

  CurvatureTargets targets = flat_targets(mesh, false);
  for (Vertex v : mesh.vertices())
    if (mesh.is_boundary(v)) targets.curvature[v] = 0;
  for (int c : corners) targets.curvature[Vertex(c)] = pi / 2;
  const EdgeData<double> lengths = edge_lengths(mesh, positions);
  ConformalMap map;
  map.target = "rectangle";
  map.outer_iterations = 1;
  const FlowRun run = flat_flow(mesh, lengths, targets, options, false, {});
  take_flow(map, run);
  if (map.status == FlowStatus::converged) {
    const std::vector<Vec2> p = layout_vertices(run.result);
    const Complex pa(p[corners[0]].x(), p[corners[0]].y()),
        pb(p[corners[1]].x(), p[corners[1]].y());
    map.vertex_uv.assign(static_cast<std::size_t>(mesh.num_vertices()), Vec2::Zero());
    for (Vertex v : mesh.vertices()) {
      if (mesh.is_isolated(v)) continue;
      const Complex z = (Complex(p[v.idx].x(), p[v.idx].y()) - pa) / (pb - pa);
      map.vertex_uv[v.idx] = Vec2(z.real(), z.imag());
    }
    map.modulus = (map.vertex_uv[corners[2]].y() + map.vertex_uv[corners[3]].y()) / 2;
    finish(map, mesh, positions);
  }
  map.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return map;
}

}  // namespace ricci
