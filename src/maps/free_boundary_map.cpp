#include "ricci/maps/free_boundary_map.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "map_common.hpp"
#include "ricci/error.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/geometry/planar.hpp"
#include "ricci/layout/flat_layout.hpp"

namespace ricci {
namespace {

// Sign of the area of (a, b, c): +1 counter-clockwise, -1 clockwise, 0 collinear (to rounding of
// the products; the inputs here are well separated or crossing far from degeneracy).
int orientation(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double d = signed_area2(a, b, c);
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

// Liang-Barsky: does the segment a-b meet the closed box [lo, hi]?
bool segment_meets_box(const Vec2& a, const Vec2& b, const Vec2& lo, const Vec2& hi) {
  double t0 = 0, t1 = 1;
  for (int k = 0; k < 2; ++k) {
    const double d = b[k] - a[k];
    if (d == 0) {
      if (a[k] < lo[k] || a[k] > hi[k]) return false;
      continue;
    }
    double enter = (lo[k] - a[k]) / d, exit = (hi[k] - a[k]) / d;
    if (enter > exit) std::swap(enter, exit);
    t0 = std::max(t0, enter);
    t1 = std::min(t1, exit);
    if (t0 > t1) return false;
  }
  return true;
}

struct CrossingSearch {
  std::span<const Vec2> p;
  int n = 0;
  double pad = 0;        // boxes are widened by this much: a conservative bucketing
  long long budget = 0;  // work left (segment tests and bucketing steps)
  std::optional<std::array<int, 2>> found;

  bool adjacent(int e, int f) const {
    return f == e + 1 || e == f + 1 || (e == 0 && f == n - 1) || (f == 0 && e == n - 1);
  }
  Vec2 a(int e) const { return p[static_cast<std::size_t>(e)]; }
  Vec2 b(int e) const { return p[static_cast<std::size_t>((e + 1) % n)]; }

  // Quadtree descent: an edge goes to every quadrant its segment meets; a box with few edges, or
  // at depth 24, tests its pairs. Stops at the first crossing or when the budget is spent.
  void search(const std::vector<int>& edges, const Vec2& lo, const Vec2& hi, int depth) {
    if (found || budget < 0) return;
    if (edges.size() <= 16 || depth >= 24) {
      for (std::size_t x = 0; x < edges.size() && !found; ++x)
        for (std::size_t y = x + 1; y < edges.size(); ++y) {
          const int e = std::min(edges[x], edges[y]), f = std::max(edges[x], edges[y]);
          if (adjacent(e, f)) continue;
          if (--budget < 0) return;
          if (segments_meet(a(e), b(e), a(f), b(f))) {
            found = std::array<int, 2>{e, f};
            return;
          }
        }
      return;
    }
    const Vec2 mid = (lo + hi) / 2;
    for (int q = 0; q < 4 && !found && budget >= 0; ++q) {
      const Vec2 qlo(q & 1 ? mid.x() : lo.x(), q & 2 ? mid.y() : lo.y());
      const Vec2 qhi(q & 1 ? hi.x() : mid.x(), q & 2 ? hi.y() : mid.y());
      const Vec2 plo = qlo - Vec2::Constant(pad), phi = qhi + Vec2::Constant(pad);
      std::vector<int> inside;
      for (int e : edges)
        if (segment_meets_box(a(e), b(e), plo, phi)) inside.push_back(e);
      budget -= static_cast<long long>(edges.size());
      search(inside, qlo, qhi, depth + 1);
    }
  }
};

}  // namespace

SelfCrossing boundary_self_crossing(std::span<const Vec2> p, long long max_work) {
  const int n = static_cast<int>(p.size());
  for (int k = 0; k < n; ++k)
    if (!p[static_cast<std::size_t>(k)].allFinite())
      throw InvalidInput(
          fmt::format("boundary_self_crossing: vertex {} of the polygon is not finite", k));
  SelfCrossing out;
  if (n < 4) return out;
  Vec2 lo = p[0], hi = p[0];
  for (const Vec2& q : p) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  CrossingSearch s;
  s.p = p;
  s.n = n;
  s.pad = 1e-12 * (hi - lo).norm();
  s.budget = max_work;
  std::vector<int> all(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) all[static_cast<std::size_t>(k)] = k;
  s.search(all, lo, hi, 0);
  out.edges = s.found;
  out.checked = s.found.has_value() || s.budget >= 0;
  return out;
}

FreeBoundaryMap map_free_boundary(const SurfaceMesh& mesh, std::span<const Vec3> positions,
                                  const MapOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  maps_detail::require_topology(mesh, 0, 1, 1, "a topological disk (genus 0, one boundary loop)",
                                "map_free_boundary");
  const CurvatureTargets targets =
      flat_targets(mesh, true);  // Kbar = 0 inside, u = 0 on the boundary
  FreeBoundaryMap map;
  map.target = "free_boundary";
  map.outer_iterations = 1;
  const maps_detail::FlowRun run = maps_detail::flat_flow(
      mesh, [&] { return edge_lengths(mesh, positions); }, targets, options, false, {});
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
      const double s = 0.5 * signed_area2(a, b, c);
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
    const SelfCrossing check = boundary_self_crossing(polygon);
    map.overlap_checked = check.checked;
    if (const auto& crossing = check.edges) {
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
