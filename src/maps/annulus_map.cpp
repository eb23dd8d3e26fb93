#include "ricci/maps/annulus_map.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <complex>
#include <numbers>

#include "map_common.hpp"
#include "ricci/topology/shortest_paths.hpp"
#include "ricci/error.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/layout/flat_layout.hpp"

namespace ricci {
namespace {

using Complex = std::complex<double>;

// Edges of a shortest path (in `lengths`) from any vertex of `from` to any vertex of `to`.
std::vector<Edge> shortest_path(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                                const BoundaryLoop& from, const BoundaryLoop& to) {
  std::vector<char> goal(static_cast<std::size_t>(mesh.num_vertices()), 0);
  for (Vertex v : to.vertices) goal[v.idx] = 1;
  const ShortestPaths sp = shortest_paths(mesh, lengths, from.vertices, goal);
  std::vector<Edge> path;
  for (int v = sp.reached; v >= 0 && sp.via[v] >= 0; v = mesh.tail(Halfedge(sp.via[v])).idx)
    path.push_back(SurfaceMesh::edge(Halfedge(sp.via[v])));
  return path;
}

// The edges along the vertex path `cut`, from its last vertex back (the order shortest_path
// gives); empty unless it runs from `from` to `to` along edges of `mesh`, touching the two loops
// only at its ends, without repeating a vertex.
std::vector<Edge> path_edges(const SurfaceMesh& mesh, const std::vector<int>& cut,
                             const BoundaryLoop& from, const BoundaryLoop& to) {
  if (cut.size() < 2) return {};
  std::vector<char> on(static_cast<std::size_t>(mesh.num_vertices()), 0);  // 1 from, 2 to
  for (Vertex v : from.vertices) on[v.idx] = 1;
  for (Vertex v : to.vertices) on[v.idx] = 2;
  std::vector<char> seen(on.size(), 0);
  for (std::size_t k = 0; k < cut.size(); ++k) {
    const int v = cut[k];
    if (v < 0 || v >= mesh.num_vertices() || seen[v]) return {};
    seen[v] = 1;
    const char want = k == 0 ? 1 : k + 1 == cut.size() ? 2 : 0;
    if (on[v] != want) return {};
  }
  std::vector<Edge> path;
  for (std::size_t k = cut.size() - 1; k > 0; --k) {
    const Halfedge h = mesh.halfedge(Vertex(cut[k]), Vertex(cut[k - 1]));
    if (!h.valid()) return {};
    path.push_back(SurfaceMesh::edge(h));
  }
  return path;
}

}  // namespace

AnnulusMap maps_detail::annulus_vertex_images(const SurfaceMesh& mesh,
                                              std::span<const Vec3> positions,
                                              const AnnulusMapOptions& options,
                                              const std::vector<int>& cut) {
  const auto start = std::chrono::steady_clock::now();
  maps_detail::require_topology(mesh, 0, 2, 2, "a topological annulus (genus 0, two boundary loops)",
                              "map_to_annulus");
  EdgeData<double> lengths = edge_lengths(mesh, positions);
  const std::vector<BoundaryLoop> loops = mesh.boundary_loops();
  AnnulusMap map;
  map.target = "annulus";
  map.outer_loop = maps_detail::choose_outer_loop(loops, lengths, options.outer, "map_to_annulus");
  const BoundaryLoop& outer = loops[map.outer_loop];
  const BoundaryLoop& inner = loops[1 - map.outer_loop];

  const CurvatureTargets targets = flat_targets(mesh, false);  // chi = 0: every target is 0
  const maps_detail::FlowRun run = maps_detail::flat_flow(
      mesh, maps_detail::lengths_once(lengths, mesh, positions), targets, options, false, {});
  maps_detail::take_flow(map, run);
  map.outer_iterations = 1;
  if (map.status == FlowStatus::converged) {
    const SurfaceMesh& tri = run.result.triangulation;
    std::vector<Edge> path;
    if (run.result.flips == 0) path = path_edges(tri, cut, inner, outer);
    if (path.empty()) path = shortest_path(tri, run.result.lengths, inner, outer);
    EdgeData<char> on_cut(static_cast<std::size_t>(tri.num_edges()), 0);
    for (Edge e : path) on_cut[e] = 1;
    const FlatLayout lay = layout_flat(tri, run.result.lengths, on_cut);
    // The translation between the two sides of the cut, from its first edge.
    const Halfedge h = SurfaceMesh::halfedge(path.front()), t = SurfaceMesh::twin(h);
    const Vec2 across = lay.corner[tri.corner(tri.next(t))] - lay.corner[tri.corner(h)];
    const Complex T(across.x(), across.y());
    const double period = std::abs(T);
    // Rotate T to the imaginary axis, with the outer boundary to the right of the inner one.
    Complex rot = Complex(0, 1) * std::conj(T) / period;
    auto mean_re = [&](const BoundaryLoop& loop, Complex r) {
      double s = 0;
      for (Vertex v : loop.vertices)
        s += (r * Complex(lay.vertex[v].x(), lay.vertex[v].y())).real();
      return s / static_cast<double>(loop.vertices.size());
    };
    if (mean_re(outer, rot) < mean_re(inner, rot)) rot = -rot;
    const double re_outer = mean_re(outer, rot), re_inner = mean_re(inner, rot);
    const double width = re_outer - re_inner;
    map.inner_radius = std::exp(-2 * std::numbers::pi * width / period);
    map.modulus = width / period;
    map.vertex_uv.assign(static_cast<std::size_t>(mesh.num_vertices()), Vec2::Zero());
    for (Vertex v : mesh.vertices()) {
      if (mesh.is_isolated(v)) continue;
      const Complex z = rot * Complex(lay.vertex[v].x(), lay.vertex[v].y()) - re_outer;
      const Complex w = std::exp(2 * std::numbers::pi * z / period);
      map.vertex_uv[v.idx] = Vec2(w.real(), w.imag());
    }
  }
  map.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return map;
}

AnnulusMap map_to_annulus(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                          const AnnulusMapOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  AnnulusMap map = maps_detail::annulus_vertex_images(mesh, positions, options);
  if (map.status == FlowStatus::converged) maps_detail::finish(map, mesh, positions);
  map.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return map;
}

}  // namespace ricci
