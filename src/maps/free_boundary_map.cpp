#include "ricci/maps/free_boundary_map.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "map_common.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/layout/flat_layout.hpp"

namespace ricci {
namespace {

// Sign of the area of (a, b, c): +1 counter-clockwise, -1 clockwise, 0 collinear (to rounding of
// the products; the inputs here are well separated or crossing far from degeneracy).
int orientation(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double d = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
  return (d > 0) - (d < 0);
}

bool on_segment(const Vec2& a, const Vec2& b, const Vec2& p) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= p.y() && p.y() <= std::max(a.y(), b.y());
}

bool segments_meet(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const int o1 = orientation(a, b, c), o2 = orientation(a, b, d);
  const int o3 = orientation(c, d, a), o4 = orientation(c, d, b);
  if (o1 != o2 && o3 != o4) return true;  // proper crossing, or an endpoint on the other edge
  return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) ||
         (o3 == 0 && on_segment(c, d, a)) || (o4 == 0 && on_segment(c, d, b));
}

}  // namespace

std::optional<std::array<int, 2>> boundary_self_crossing(std::span<const Vec2> p) {
  const int n = static_cast<int>(p.size());
  if (n < 4) return std::nullopt;
  Vec2 lo = p[0], hi = p[0];
  for (const Vec2& q : p) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const Vec2 extent = (hi - lo).cwiseMax(Vec2::Constant(1e-300));
  const double cell = std::sqrt(extent.x() * extent.y() / n) + 1e-300;
  const int gx = std::clamp(static_cast<int>(extent.x() / cell) + 1, 1, 4 * n);
  const int gy = std::clamp(static_cast<int>(extent.y() / cell) + 1, 1, 4 * n);
  auto cx = [&](double x) {
    return std::clamp(static_cast<int>((x - lo.x()) / extent.x() * gx), 0, gx - 1);
  };
  auto cy = [&](double y) {
    return std::clamp(static_cast<int>((y - lo.y()) / extent.y() * gy), 0, gy - 1);
  };
  std::vector<std::pair<long long, int>> bucket;  // (cell, edge)
  bucket.reserve(2 * static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const Vec2& a = p[k];
    const Vec2& b = p[(k + 1) % n];
    for (int i = cx(std::min(a.x(), b.x())); i <= cx(std::max(a.x(), b.x())); ++i)
      for (int j = cy(std::min(a.y(), b.y())); j <= cy(std::max(a.y(), b.y())); ++j)
        bucket.emplace_back(static_cast<long long>(j) * gx + i, k);
  }
  std::sort(bucket.begin(), bucket.end());
  std::optional<std::array<int, 2>> first;
  for (std::size_t s = 0; s < bucket.size();) {
    std::size_t t = s;
    while (t < bucket.size() && bucket[t].first == bucket[s].first) ++t;
    for (std::size_t x = s; x < t; ++x)
      for (std::size_t y = x + 1; y < t; ++y) {
        const int e = bucket[x].second, f = bucket[y].second;  // e < f (sorted within a cell)
        if (f == e + 1 || (e == 0 && f == n - 1)) continue;    // adjacent: they share a vertex
        if (first && std::array<int, 2>{e, f} >= *first) continue;
        if (segments_meet(p[e], p[(e + 1) % n], p[f], p[(f + 1) % n])) first = {e, f};
      }
    s = t;
  }
  return first;
}

FreeBoundaryMap map_free_boundary(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                                  const MapOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  maps_detail::require_topology(mesh, 0, 1, 1, "a topological disk (genus 0, one boundary loop)",
                                "map_free_boundary");
  const EdgeData<double> lengths = edge_lengths(mesh, positions);
  const CurvatureTargets targets =
      flat_targets(mesh, true);  // Kbar = 0 inside, u = 0 on the boundary
  FreeBoundaryMap map;
  map.target = "free_boundary";
  map.outer_iterations = 1;
  const maps_detail::FlowRun run =
      maps_detail::flat_flow(mesh, lengths, targets, options, false, {});
  maps_detail::take_flow(map, run);
  if (map.status == FlowStatus::converged) {
    const FlatLayout layout = layout_flat(run.result.triangulation, run.result.lengths);
    map.vertex_uv = layout.vertex.raw();
    // Area centroid of the image at the origin.
    const SurfaceMesh& tri = run.result.triangulation;
    Vec2 moment = Vec2::Zero();
    double area = 0;
    for (Face f : tri.faces()) {
      const auto vs = tri.face_vertices(f);
      const Vec2 a = map.vertex_uv[vs[0].idx], b = map.vertex_uv[vs[1].idx],
                 c = map.vertex_uv[vs[2].idx];
      const double s =
          0.5 * ((b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x()));
      area += s;
      moment += s * (a + b + c) / 3;
    }
    const Vec2 centroid = area > 0 ? Vec2(moment / area) : Vec2::Zero();
    for (Vertex v : mesh.vertices())
      map.vertex_uv[v.idx] =
          mesh.is_isolated(v) ? Vec2::Zero() : Vec2(map.vertex_uv[v.idx] - centroid);
    map.area = area;
    const BoundaryLoop loop = mesh.boundary_loops()[0];
    std::vector<Vec2> polygon;
    polygon.reserve(loop.vertices.size());
    for (Vertex v : loop.vertices) polygon.push_back(map.vertex_uv[v.idx]);
    for (std::size_t k = 0; k < polygon.size(); ++k)
      map.boundary_length += (polygon[(k + 1) % polygon.size()] - polygon[k]).norm();
    if (const auto crossing = boundary_self_crossing(polygon)) {
      const auto n = loop.vertices.size();
      const auto e = static_cast<std::size_t>((*crossing)[0]),
                 f = static_cast<std::size_t>((*crossing)[1]);
      map.overlap = std::array<int, 4>{loop.vertices[e].idx, loop.vertices[(e + 1) % n].idx,
                                       loop.vertices[f].idx, loop.vertices[(f + 1) % n].idx};
    }
    maps_detail::finish(map, mesh, positions);
  }
  map.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return map;
}

}  // namespace ricci
