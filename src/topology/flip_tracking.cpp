#include "ricci/topology/flip_tracking.hpp"

#include <algorithm>

namespace ricci {

std::optional<std::vector<TrackedEdge>> track_edges(const SurfaceMesh& input,
                                                    const std::vector<int>& flips,
                                                    SurfaceMesh* flipped) {
  SurfaceMesh cur = input;
  const auto ne = static_cast<std::size_t>(input.num_edges());
  std::vector<TrackedEdge> paths(ne);
  // The paths that cross, or run along, each edge (possibly stale: checked when used).
  std::vector<std::vector<int>> touching(ne);
  for (Edge e : input.edges()) {
    const Halfedge h = SurfaceMesh::halfedge(e);
    paths[static_cast<std::size_t>(e.idx)] = {input.tail(h), input.tip(h), {}, {}, {}, h};
    touching[static_cast<std::size_t>(e.idx)].push_back(e.idx);
  }
  std::vector<int> stamp(ne, -1);
  for (std::size_t step = 0; step < flips.size(); ++step) {
    const Edge e(flips[step]);
    if (e.idx < 0 || static_cast<std::size_t>(e.idx) >= ne) return std::nullopt;
    const Halfedge h = SurfaceMesh::halfedge(e), t = SurfaceMesh::twin(h);
    if (cur.is_boundary(h) || cur.is_boundary(t)) return std::nullopt;
    const Face F1 = cur.face(h), F2 = cur.face(t);
    // Corners before the flip: F1 = (i: h, j: a1, k: a2), F2 = (j: t, i: b1, l: b2); after it
    // F1' = (l: h, k: a2, i: b1), F2' = (k: t, l: b2, j: a1).
    const Halfedge a1 = cur.next(h), a2 = cur.next(a1), b1 = cur.next(t), b2 = cur.next(b1);
    const Edge ea1 = SurfaceMesh::edge(a1), ea2 = SurfaceMesh::edge(a2),
               eb1 = SurfaceMesh::edge(b1), eb2 = SurfaceMesh::edge(b2);
    if (F1 == F2 || ea1 == ea2 || ea1 == eb1 || ea1 == eb2 || ea2 == eb1 || ea2 == eb2 ||
        eb1 == eb2 || ea1 == e || ea2 == e || eb1 == e || eb2 == e)
      return std::nullopt;
    // Side of the new diagonal: +1 for A, -1 for B, 0 on it.
    auto corner_side = [&](Halfedge c) { return (c == h || c == b1) ? 1 : (c == t || c == a1) ? -1 : 0; };
    auto edge_side = [&](Edge x) { return (x == ea2 || x == eb1) ? 1 : -1; };
    // A corner of the quad after the flip, in F1' (in_first) or F2'.
    auto new_corner = [&](Halfedge c, bool in_first) {
      const int s = corner_side(c);
      if (s > 0) return b1;
      if (s < 0) return a1;
      const bool k = c == a2;  // else c == b2, the corner l
      return in_first ? (k ? a2 : h) : (k ? t : b2);
    };
    // The paths to redo.
    std::vector<int> candidates;
    for (const Edge x : {e, ea1, ea2, eb1, eb2})
      for (int p : touching[static_cast<std::size_t>(x.idx)])
        if (stamp[static_cast<std::size_t>(p)] != static_cast<int>(step)) {
          stamp[static_cast<std::size_t>(p)] = static_cast<int>(step);
          candidates.push_back(p);
        }
    std::vector<std::pair<int, TrackedEdge>> redone;
    for (int p : candidates) {
      const TrackedEdge& old = paths[static_cast<std::size_t>(p)];
      TrackedEdge next{old.from, old.to, {}, old.start, old.end, Halfedge()};
      if (old.crossings.empty()) {
        if (SurfaceMesh::edge(old.along) != e) continue;  // along a side: unchanged
        // Along the old diagonal, from i to j or back: across the new one.
        const bool from_i = old.along == h;
        next.crossings.push_back(from_i ? h : t);
        next.start = from_i ? b1 : a1;
        next.end = from_i ? a1 : b1;
        redone.emplace_back(p, std::move(next));
        continue;
      }
      // The faces visited: face(c_0), then face(twin(c_q)) after each crossing c_q.
      const std::vector<Halfedge>& c = old.crossings;
      const std::size_t m = c.size();
      auto face_at = [&](std::size_t q) {
        return q == 0 ? cur.face(c[0]) : cur.face(SurfaceMesh::twin(c[q - 1]));
      };
      auto in_quad = [&](std::size_t q) { return face_at(q) == F1 || face_at(q) == F2; };
      bool touches = false;
      for (std::size_t q = 0; q <= m && !touches; ++q) touches = in_quad(q);
      if (!touches) continue;
      for (std::size_t q = 0; q <= m;) {
        if (!in_quad(q)) {
          if (q < m) next.crossings.push_back(c[q]);
          ++q;
          continue;
        }
        // A run of faces q..r in the quad.
        std::size_t r = q;
        while (r < m && in_quad(r + 1)) ++r;
        const int enter = q == 0 ? corner_side(old.start) : edge_side(SurfaceMesh::edge(c[q - 1]));
        const int leave = r == m ? corner_side(old.end) : edge_side(SurfaceMesh::edge(c[r]));
        if (enter == 0 && leave == 0) {
          // From k to l or back: the path is the new edge (it starts and ends in this run).
          if (q != 0 || r != m) return std::nullopt;
          next.along = old.start == a2 ? t : h;  // t runs k -> l, h l -> k
          next.crossings.clear();
          break;
        }
        // F1' holds A, F2' holds B; a run between A and B crosses the new diagonal.
        const bool starts_first = enter > 0 || (enter == 0 && leave > 0);
        const bool ends_first = leave > 0 || (leave == 0 && enter > 0);
        if (q == 0) next.start = new_corner(old.start, starts_first);
        if (starts_first != ends_first) next.crossings.push_back(starts_first ? h : t);
        if (r == m) next.end = new_corner(old.end, ends_first);
        if (r < m) next.crossings.push_back(c[r]);
        q = r + 1;
      }
      redone.emplace_back(p, std::move(next));
    }
    if (!cur.flip(e)) return std::nullopt;
    for (auto& [p, path] : redone) {
      for (Halfedge x : path.crossings)
        if (SurfaceMesh::edge(x) == e) touching[static_cast<std::size_t>(e.idx)].push_back(p);
      if (path.crossings.empty() && path.along.valid())
        touching[static_cast<std::size_t>(SurfaceMesh::edge(path.along).idx)].push_back(p);
      paths[static_cast<std::size_t>(p)] = std::move(path);
    }
    // Drop the entries of paths that no longer touch e.
    std::vector<int>& list = touching[static_cast<std::size_t>(e.idx)];
    std::vector<int> kept;
    for (int p : list) {
      const TrackedEdge& path = paths[static_cast<std::size_t>(p)];
      bool on = path.crossings.empty() && SurfaceMesh::edge(path.along) == e;
      for (Halfedge x : path.crossings) on = on || SurfaceMesh::edge(x) == e;
      if (on && std::find(kept.begin(), kept.end(), p) == kept.end()) kept.push_back(p);
    }
    list = std::move(kept);
  }
  // The paths must be walks through the faces from their start corner to their end corner.
  for (const TrackedEdge& p : paths) {
    if (p.crossings.empty()) {
      if (!p.along.valid() || cur.tail(p.along) != p.from || cur.tip(p.along) != p.to)
        return std::nullopt;
      continue;
    }
    bool ok = cur.tail(p.start) == p.from && cur.tail(p.end) == p.to &&
              cur.face(p.start) == cur.face(p.crossings.front()) &&
              cur.face(p.end) == cur.face(SurfaceMesh::twin(p.crossings.back()));
    for (std::size_t q = 0; ok && q + 1 < p.crossings.size(); ++q)
      ok = cur.face(p.crossings[q + 1]) == cur.face(SurfaceMesh::twin(p.crossings[q]));
    if (!ok) return std::nullopt;
  }
  if (flipped) *flipped = cur;
  return paths;
}

}  // namespace ricci
