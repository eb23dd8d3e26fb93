#include "ricci/topology/canonical_system.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <tuple>

#include "closed_surface.hpp"
#include "ricci/error.hpp"
#include "ricci/geometry/hyperbolic_subdivision.hpp"

namespace ricci {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using Path = std::vector<Halfedge>;

struct Tree {
  std::vector<double> dist;
  std::vector<int> via;  // halfedge into each vertex (-1: a source or unreached)
};

// Dijkstra from seeds (vertex, distance, halfedge into it or -1) over edges not cut, into vertices
// not blocked; terminals are reached (blocked or not) but not passed through.
Tree dijkstra(const SurfaceMesh& m, const std::vector<double>& weight,
              const std::vector<std::tuple<int, double, int>>& seeds,
              const std::vector<char>& blocked, const std::vector<char>& cut,
              const std::vector<char>* terminal = nullptr) {
  const auto nv = static_cast<std::size_t>(m.num_vertices());
  Tree t{std::vector<double>(nv, kInf), std::vector<int>(nv, -1)};
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  for (const auto& [v, d, h] : seeds)
    if (d < t.dist[static_cast<std::size_t>(v)]) {
      t.dist[static_cast<std::size_t>(v)] = d;
      t.via[static_cast<std::size_t>(v)] = h;
      heap.emplace(d, v);
    }
  std::vector<char> done(nv, 0);
  while (!heap.empty()) {
    const double d = heap.top().first;  // (no structured binding: lambdas below capture it)
    const int v = heap.top().second;
    heap.pop();
    const auto vs = static_cast<std::size_t>(v);
    if (done[vs]) continue;
    done[vs] = 1;
    if (terminal && (*terminal)[vs]) continue;
    m.for_each_outgoing(Vertex(v), [&](Halfedge h) {
      const auto w = static_cast<std::size_t>(m.tip(h).idx);
      const auto e = static_cast<std::size_t>(SurfaceMesh::edge(h).idx);
      if (cut[e] || (blocked[w] && !(terminal && (*terminal)[w]))) return;
      const double nd = d + weight[e];
      if (nd < t.dist[w]) {
        t.dist[w] = nd;
        t.via[w] = h.idx;
        heap.emplace(nd, static_cast<int>(w));
      }
    });
  }
  return t;
}

Path path_to(const SurfaceMesh& m, const Tree& t, int v) {
  Path p;
  while (t.via[static_cast<std::size_t>(v)] >= 0) {
    const Halfedge h(t.via[static_cast<std::size_t>(v)]);
    p.push_back(h);
    v = m.tail(h).idx;
  }
  std::reverse(p.begin(), p.end());
  return p;
}

// The next outgoing halfedge counter-clockwise about tail(x) (through face(x)).
Halfedge ccw(const SurfaceMesh& m, Halfedge x) { return SurfaceMesh::twin(m.next(m.next(x))); }

// Outgoing halfedges at the j-th vertex of closed curve c on its left and on its right.
void sides(const SurfaceMesh& m, const Path& c, std::size_t j, Path& left, Path& right) {
  const Halfedge in = c[(j + c.size() - 1) % c.size()], out = c[j];
  left.clear();
  right.clear();
  Halfedge x = ccw(m, out);
  for (; x != SurfaceMesh::twin(in); x = ccw(m, x)) left.push_back(x);
  for (x = ccw(m, x); x != out; x = ccw(m, x)) right.push_back(x);
}

bool faces_connected(const SurfaceMesh& m, const std::vector<char>& cut) {
  std::vector<char> seen(static_cast<std::size_t>(m.num_faces()), 0);
  std::vector<int> stack{0};
  seen[0] = 1;
  int count = 1;
  while (!stack.empty()) {
    const int f = stack.back();
    stack.pop_back();
    Halfedge h = m.halfedge(Face(f));
    for (int k = 0; k < 3; ++k, h = m.next(h)) {
      if (cut[static_cast<std::size_t>(SurfaceMesh::edge(h).idx)]) continue;
      const int g = m.face(SurfaceMesh::twin(h)).idx;
      if (!seen[static_cast<std::size_t>(g)]) {
        seen[static_cast<std::size_t>(g)] = 1;
        ++count;
        stack.push_back(g);
      }
    }
  }
  return count == m.num_faces();
}

double length_of(const Path& p, const EdgeData<double>& lengths) {
  double s = 0;
  for (Halfedge h : p) s += lengths[SurfaceMesh::edge(h)];
  return s;
}

// Step 1 of the header: g vertex-disjoint meridians, jointly nonseparating.
std::vector<Path> meridians(const SurfaceMesh& m, const EdgeData<double>& lengths, int root,
                            int genus, int sources, bool ring, std::string& failure) {
  const auto nv = static_cast<std::size_t>(m.num_vertices());
  const auto ne = static_cast<std::size_t>(m.num_edges());
  const std::vector<double>& w = lengths.raw();
  std::vector<char> near(nv, 0), cut(ne, 0);  // near: on or next to a meridian, or the root
  near[static_cast<std::size_t>(root)] = 1;
  std::vector<Path> out;
  for (int i = 0; i < genus; ++i) {
    // Sources by farthest-point sampling (unreached vertices count as farthest, so every
    // region of the cut surface gets one).
    std::vector<int> src;
    {
      std::vector<double> nearest(nv, kInf);
      int s = root;
      for (int k = 0; k < sources && s >= 0; ++k) {
        src.push_back(s);
        const Tree t = dijkstra(m, w, {{s, 0.0, -1}}, near, cut);
        s = -1;
        for (std::size_t v = 0; v < nv; ++v) {
          nearest[v] = std::min(nearest[v], t.dist[v]);
          if (!near[v] && !m.is_isolated(Vertex(static_cast<int>(v))) &&
              (s < 0 || nearest[v] > nearest[static_cast<std::size_t>(s)]))
            s = static_cast<int>(v);
        }
      }
    }
    double best_length = kInf;
    Path best;
    for (int s : src) {
      const Tree t = dijkstra(m, w, {{s, 0.0, -1}}, near, cut);
      std::vector<char> in_tree(ne, 0);
      for (std::size_t v = 0; v < nv; ++v)
        if (t.via[v] >= 0) in_tree[static_cast<std::size_t>(SurfaceMesh::edge(Halfedge(t.via[v])).idx)] = 1;
      // Tree-cotree: loop lengths sigma(e) = d(u) + l(e) + d(v); a maximum dual spanning tree
      // over the rest leaves the candidate edges (Erickson and Whittlesey).
      std::vector<double> sigma(ne, kInf);
      std::vector<int> order;
      for (std::size_t e = 0; e < ne; ++e) {
        if (in_tree[e] || cut[e]) continue;
        order.push_back(static_cast<int>(e));
        const Halfedge h = SurfaceMesh::halfedge(Edge(static_cast<int>(e)));
        const auto a = static_cast<std::size_t>(m.tail(h).idx),
                   b = static_cast<std::size_t>(m.tip(h).idx);
        if (!near[a] && !near[b]) sigma[e] = t.dist[a] + w[e] + t.dist[b];
      }
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        return sigma[static_cast<std::size_t>(a)] > sigma[static_cast<std::size_t>(b)];
      });
      std::vector<int> parent(static_cast<std::size_t>(m.num_faces()));
      std::iota(parent.begin(), parent.end(), 0);
      auto find = [&](int x) {
        while (parent[static_cast<std::size_t>(x)] != x)
          x = parent[static_cast<std::size_t>(x)] =
              parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
        return x;
      };
      std::vector<int> candidates;
      for (int e : order) {
        const Halfedge h = SurfaceMesh::halfedge(Edge(e));
        const int f = find(m.face(h).idx), g = find(m.face(SurfaceMesh::twin(h)).idx);
        if (f != g) {
          parent[static_cast<std::size_t>(f)] = g;
        } else if (std::isfinite(sigma[static_cast<std::size_t>(e)])) {
          candidates.push_back(e);
        }
      }
      std::sort(candidates.begin(), candidates.end(), [&](int a, int b) {
        return sigma[static_cast<std::size_t>(a)] < sigma[static_cast<std::size_t>(b)];
      });
      for (int e : candidates) {
        if (sigma[static_cast<std::size_t>(e)] >= best_length) break;
        const Halfedge h = SurfaceMesh::halfedge(Edge(e));
        const Path pa = path_to(m, t, m.tail(h).idx), pb = path_to(m, t, m.tip(h).idx);
        std::size_t k = 0;
        while (k < pa.size() && k < pb.size() && pa[k] == pb[k]) ++k;
        if (k == 0 && near[static_cast<std::size_t>(s)]) continue;  // through the root
        Path cycle(pa.begin() + static_cast<std::ptrdiff_t>(k), pa.end());
        cycle.push_back(h);
        for (std::size_t j = pb.size(); j-- > k;) cycle.push_back(SurfaceMesh::twin(pb[j]));
        std::vector<char> trial = cut;
        for (Halfedge x : cycle) trial[static_cast<std::size_t>(SurfaceMesh::edge(x).idx)] = 1;
        if (!faces_connected(m, trial)) continue;  // separating
        best_length = length_of(cycle, lengths);
        best = std::move(cycle);
        break;
      }
    }
    if (best.empty()) {
      failure = fmt::format("no nonseparating cycle left for meridian {} of {}", i + 1, genus);
      return {};
    }
    for (Halfedge x : best) {
      cut[static_cast<std::size_t>(SurfaceMesh::edge(x).idx)] = 1;
      if (ring)
        m.for_each_outgoing(m.tail(x), [&](Halfedge y) { near[static_cast<std::size_t>(m.tip(y).idx)] = 1; });
      near[static_cast<std::size_t>(m.tail(x).idx)] = 1;
    }
    out.push_back(std::move(best));
  }
  return out;
}

// A path of `coarse` on subdivide_intrinsic(coarse): each halfedge ab becomes a m, m b.
Path refine_path(const SurfaceMesh& coarse, const SurfaceMesh& fine, const Path& p) {
  Path out;
  const int nv = coarse.num_vertices();
  for (Halfedge h : p) {
    const int a = coarse.tail(h).idx, b = coarse.tip(h).idx, mid = nv + SurfaceMesh::edge(h).idx;
    out.push_back(fine.halfedge(Vertex(a), Vertex(mid)));
    out.push_back(fine.halfedge(Vertex(mid), Vertex(b)));
  }
  return out;
}

// For each halfedge of subdivide_intrinsic(coarse), the coarse halfedge it lies on (-1 inside a
// coarse face): child c of face f = (h0, h1, h2) has its corner k's halfedge on
//   c = 0 (a, m0, m2): h0, -, h2;   c = 1 (m0, b, m1): h0, h1, -;   c = 2 (m2, m1, c): -, h1, h2.
std::vector<int> parent_halfedges(const SurfaceMesh& coarse, const SurfaceMesh& fine) {
  std::vector<int> parent(static_cast<std::size_t>(fine.num_halfedges()), -1);
  static constexpr int kOn[3][3] = {{0, -1, 2}, {0, 1, -1}, {-1, 1, 2}};
  for (Face f : coarse.faces()) {
    const Halfedge h0 = coarse.halfedge(f), h[3] = {h0, coarse.next(h0), coarse.next(coarse.next(h0))};
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k)
        if (kOn[c][k] >= 0) {
          const Halfedge x = fine.halfedge(Corner(3 * (4 * f.idx + c) + k));
          parent[static_cast<std::size_t>(x.idx)] = h[kOn[c][k]].idx;
          parent[static_cast<std::size_t>(SurfaceMesh::twin(x).idx)] =
              SurfaceMesh::twin(h[kOn[c][k]]).idx;
        }
  }
  return parent;
}

// The loops' walks (holonomy()'s turning clockwise about each vertex, through the faces left of
// the path) as crossings of the input's edges.
std::vector<std::vector<Halfedge>> input_crossings(const SurfaceMesh& input,
                                                   const std::vector<SurfaceMesh>& refined,
                                                   const HomologyBasis& basis) {
  const SurfaceMesh& fine = refined.empty() ? input : refined.back();
  // The input halfedge each fine halfedge lies on, and the input face of each fine face.
  std::vector<int> on(static_cast<std::size_t>(fine.num_halfedges()));
  std::iota(on.begin(), on.end(), 0);
  for (std::size_t k = refined.size(); k-- > 0;) {
    const SurfaceMesh& coarse = k == 0 ? input : refined[k - 1];
    const std::vector<int> parent = parent_halfedges(coarse, refined[k]);
    for (int& x : on)
      if (x >= 0) x = parent[static_cast<std::size_t>(x)];
  }
  // The walk starts along the fine halfedge on input.halfedge(root), from the root.
  const Halfedge start_input = input.halfedge(basis.root);
  Halfedge start;
  fine.for_each_outgoing(basis.root, [&](Halfedge h) {
    if (on[static_cast<std::size_t>(h.idx)] == start_input.idx) start = h;
  });
  std::vector<std::vector<Halfedge>> out;
  for (const auto& loop : basis.loops) {
    std::vector<Halfedge> c;
    auto turn = [&](Halfedge from, Halfedge to) {
      for (Halfedge y = from; y != to; y = fine.next(SurfaceMesh::twin(y))) {
        // On an input edge (even one between two sides of the same input face): a crossing.
        if (on[static_cast<std::size_t>(y.idx)] >= 0) c.push_back(Halfedge(on[static_cast<std::size_t>(y.idx)]));
      }
    };
    Halfedge out_h = start;
    for (Halfedge h : loop) {
      turn(out_h, h);
      out_h = fine.next(h);
    }
    turn(out_h, start);
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace

CanonicalSystem canonical_system(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                                 Vertex root, const CanonicalSystemOptions& options) {
  topology_detail::require_closed_surface(mesh, "canonical_system");
  const int chi = mesh.num_vertices() - mesh.num_edges() + mesh.num_faces();
  int isolated = 0;
  for (Vertex v : mesh.vertices()) isolated += mesh.is_isolated(v) ? 1 : 0;
  const int genus = (2 - (chi - isolated)) / 2;
  if (genus < 1) throw TopologyError("canonical_system: a sphere has no loops");
  if (lengths.size() != static_cast<std::size_t>(mesh.num_edges()))
    throw InvalidInput(fmt::format("canonical_system: {} lengths for {} edges", lengths.size(),
                                   mesh.num_edges()));
  if (!root.valid() || root.idx >= mesh.num_vertices() || mesh.is_isolated(root))
    throw InvalidInput(fmt::format("canonical_system: root {} is no vertex with faces", root.idx));

  CanonicalSystem out;
  std::vector<Path> mer, arcs;
  const SurfaceMesh* m = &mesh;
  out.lengths = lengths;
  auto refine = [&] {
    SurfaceMesh fine = subdivide_intrinsic(*m);
    out.lengths = subdivide_hyperbolic_lengths(*m, out.lengths, fine);
    for (Path& c : mer) c = refine_path(*m, fine, c);
    for (Path& c : arcs) c = refine_path(*m, fine, c);
    out.refined.push_back(std::move(fine));
    m = &out.refined.back();
  };
  while (static_cast<int>(out.refined.size()) < options.min_refinements) refine();
  // Meridians a ring apart leave room for the arcs; where the rings leave no room for all g, they
  // may run side by side, and where disjoint ones do not fit either (a thin handle whose cycles
  // all pass through earlier meridians), on the subdivided mesh.
  while (true) {
    for (const bool ring : {true, false}) {
      out.failure.clear();
      mer = meridians(*m, out.lengths, root.idx, genus, options.sources, ring, out.failure);
      if (out.ok()) break;
    }
    if (out.ok()) break;
    if (static_cast<int>(out.refined.size()) >= options.max_refinements) return out;
    refine();
  }
  while (true) {
    const auto nv = static_cast<std::size_t>(m->num_vertices());
    const auto ne = static_cast<std::size_t>(m->num_edges());
    std::vector<char> blocked(nv, 0), cut(ne, 0), beside(nv, 0);
    auto take = [&](const Path& c) {
      for (Halfedge x : c) {
        cut[static_cast<std::size_t>(SurfaceMesh::edge(x).idx)] = 1;
        blocked[static_cast<std::size_t>(m->tail(x).idx)] = 1;
        blocked[static_cast<std::size_t>(m->tip(x).idx)] = 1;
      }
      for (Halfedge x : c)
        m->for_each_outgoing(m->tail(x), [&](Halfedge y) { beside[static_cast<std::size_t>(m->tip(y).idx)] = 1; });
    };
    for (const Path& c : mer) take(c);
    for (const Path& c : arcs) take(c);
    std::vector<double> weight(ne);
    auto reweigh = [&] {
      for (std::size_t e = 0; e < ne; ++e) {
        const Halfedge h = SurfaceMesh::halfedge(Edge(static_cast<int>(e)));
        const bool close = beside[static_cast<std::size_t>(m->tail(h).idx)] ||
                           beside[static_cast<std::size_t>(m->tip(h).idx)];
        weight[e] = out.lengths.raw()[e] * (close ? options.clearance : 1.0);
      }
    };
    reweigh();
    blocked[static_cast<std::size_t>(root.idx)] = 1;  // arcs keep off the root
    bool stuck = false;
    while (arcs.size() < mer.size()) {
      // Step 2: from the left of m_i to its right, one multi-source search.
      const Path& c = mer[arcs.size()];
      std::vector<std::tuple<int, double, int>> seeds;
      std::vector<int> close_by(nv, -1);  // the cheapest right-side halfedge into each vertex
      Path left, right;
      for (std::size_t j = 0; j < c.size(); ++j) {
        sides(*m, c, j, left, right);
        for (Halfedge y : left) {
          const auto w = static_cast<std::size_t>(m->tip(y).idx);
          const auto e = static_cast<std::size_t>(SurfaceMesh::edge(y).idx);
          if (!blocked[w] && !cut[e]) seeds.emplace_back(static_cast<int>(w), weight[e], y.idx);
        }
        for (Halfedge y : right) {
          const auto w = static_cast<std::size_t>(m->tip(y).idx);
          const auto e = static_cast<std::size_t>(SurfaceMesh::edge(y).idx);
          if (blocked[w] || cut[e]) continue;
          if (close_by[w] < 0 || weight[e] < weight[static_cast<std::size_t>(SurfaceMesh::edge(Halfedge(close_by[w])).idx)])
            close_by[w] = y.idx;
        }
      }
      const Tree t = dijkstra(*m, weight, seeds, blocked, cut);
      int end = -1;
      double best = kInf;
      for (std::size_t w = 0; w < nv; ++w) {
        if (close_by[w] < 0) continue;
        const double d = t.dist[w] + weight[static_cast<std::size_t>(SurfaceMesh::edge(Halfedge(close_by[w])).idx)];
        if (d < best) {
          best = d;
          end = static_cast<int>(w);
        }
      }
      if (end < 0) {
        stuck = true;
        break;
      }
      Path arc = path_to(*m, t, end);  // starts with the seed halfedge off the meridian
      arc.push_back(SurfaceMesh::twin(Halfedge(close_by[static_cast<std::size_t>(end)])));
      take(arc);
      reweigh();
      arcs.push_back(std::move(arc));
    }
    if (!stuck) {
      // Step 3: spokes. Dijkstra from the root with every handle contracted to a point (reaching
      // one vertex of a handle reaches all of it), so the spokes form a tree through the
      // handles: a spoke may run from one handle to the next, even along a single edge between
      // them where the curves leave no free vertex in between.
      std::vector<int> handle(nv, -1);
      std::vector<std::vector<int>> members(mer.size());
      for (std::size_t i = 0; i < mer.size(); ++i)
        for (const Path* p : {&mer[i], &arcs[i]})
          for (Halfedge x : *p)
            for (const int v : {m->tail(x).idx, m->tip(x).idx})
              if (handle[static_cast<std::size_t>(v)] < 0) {
                handle[static_cast<std::size_t>(v)] = static_cast<int>(i);
                members[i].push_back(v);
              }
      // Labels: (v, 0) for free vertices and for a handle vertex reached across free space (an
      // entry into its handle, taken only if the handle has none yet); (v, 1) for a handle vertex
      // reached along its handle's curves from the handle's entry. Only (v, 1) labels lead on
      // into free space, so each handle is entered once and the spokes form a tree through the
      // contracted handles.
      std::vector<double> dist0(nv, kInf), dist1(nv, kInf);
      std::vector<int> via0(nv, -1), entry(mer.size(), -1);
      {
        using Item = std::tuple<double, int, int>;  // distance, vertex, label kind
        std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
        dist0[static_cast<std::size_t>(root.idx)] = 0;
        heap.emplace(0.0, root.idx, 0);
        std::vector<char> done0(nv, 0), done1(nv, 0);
        auto leave = [&](int v, double d) {  // into free space
          m->for_each_outgoing(Vertex(v), [&](Halfedge h) {
            const auto w = static_cast<std::size_t>(m->tip(h).idx);
            const auto e = static_cast<std::size_t>(SurfaceMesh::edge(h).idx);
            if (cut[e]) return;
            if (handle[w] >= 0 && entry[static_cast<std::size_t>(handle[w])] >= 0) return;
            const double nd = d + weight[e];
            if (nd < dist0[w]) {
              dist0[w] = nd;
              via0[w] = h.idx;
              heap.emplace(nd, static_cast<int>(w), 0);
            }
          });
        };
        while (!heap.empty()) {
          const auto [d0, v, kind] = heap.top();
          const double d = d0;  // captured by the lambdas below (clang refuses bindings)
          heap.pop();
          const auto vs = static_cast<std::size_t>(v);
          const int i = handle[vs];
          if (kind == 0) {
            if (done0[vs]) continue;
            done0[vs] = 1;
            if (i < 0) {
              leave(v, d);
              continue;
            }
            if (entry[static_cast<std::size_t>(i)] >= 0) continue;  // entered elsewhere first
            entry[static_cast<std::size_t>(i)] = v;
            if (d < dist1[vs]) {
              dist1[vs] = d;
              heap.emplace(d, v, 1);
            }
            continue;
          }
          if (done1[vs]) continue;
          done1[vs] = 1;
          leave(v, d);
          m->for_each_outgoing(Vertex(v), [&](Halfedge h) {  // along the handle's curves
            const auto w = static_cast<std::size_t>(m->tip(h).idx);
            const auto e = static_cast<std::size_t>(SurfaceMesh::edge(h).idx);
            if (!cut[e] || handle[w] != i) return;
            const double nd = d + options.traverse_cost * out.lengths.raw()[e];
            if (nd < dist1[w]) {
              dist1[w] = nd;
              heap.emplace(nd, static_cast<int>(w), 1);
            }
          });
        }
      }
      const std::vector<int>& via = via0;
      if (std::find(entry.begin(), entry.end(), -1) == entry.end()) {
        std::vector<char> graph(ne, 0);
        for (std::size_t i = 0; i < mer.size(); ++i) {
          for (const Path* p : {&mer[i], &arcs[i]})
            for (Halfedge x : *p) graph[static_cast<std::size_t>(SurfaceMesh::edge(x).idx)] = 1;
          // The spoke into handle i: back from its entry to the root or to another handle.
          int v = entry[i];
          while (via[static_cast<std::size_t>(v)] >= 0) {
            const Halfedge h(via[static_cast<std::size_t>(v)]);
            graph[static_cast<std::size_t>(SurfaceMesh::edge(h).idx)] = 1;
            v = m->tail(h).idx;
            if (handle[static_cast<std::size_t>(v)] >= 0) break;
          }
        }
        // The loops: a shortest-path tree of the cut graph from the root, and its 2g other edges.
        std::vector<char> off_graph(ne);
        for (std::size_t e = 0; e < ne; ++e) off_graph[e] = graph[e] ? 0 : 1;
        const Tree g = dijkstra(*m, out.lengths.raw(), {{root.idx, 0.0, -1}},
                                std::vector<char>(nv, 0), off_graph);
        std::vector<char> in_tree(ne, 0);
        for (std::size_t v = 0; v < nv; ++v)
          if (g.via[v] >= 0) in_tree[static_cast<std::size_t>(SurfaceMesh::edge(Halfedge(g.via[v])).idx)] = 1;
        HomologyBasis& b = out.basis;
        b.root = root;
        b.cut = EdgeData<char>(ne, 0);
        for (std::size_t e = 0; e < ne; ++e)
          if (graph[e]) {
            b.cut.raw()[e] = 1;
            if (!in_tree[e]) b.generators.push_back(Edge(static_cast<int>(e)));
          }
        if (static_cast<int>(b.generators.size()) != 2 * genus) {
          out.failure = fmt::format("the cut graph has {} independent cycles, not {}",
                                    b.generators.size(), 2 * genus);
          return out;
        }
        // One disk: the faces stay connected across the uncut edges (2g cycles alone do not
        // say that), and its boundary reads each loop once each way.
        if (!faces_connected(*m, graph)) {
          out.failure = "the cut graph separates the surface";
          return out;
        }
        for (Edge e : b.generators) {
          const Halfedge h = SurfaceMesh::halfedge(e);
          Path loop = path_to(*m, g, m->tail(h).idx);
          loop.push_back(h);
          const Path back = path_to(*m, g, m->tip(h).idx);
          for (std::size_t j = back.size(); j-- > 0;) loop.push_back(SurfaceMesh::twin(back[j]));
          b.loop_lengths.push_back(length_of(loop, out.lengths));
          b.loops.push_back(std::move(loop));
        }
        if (boundary_word(*m, b).size() != static_cast<std::size_t>(4 * genus)) {
          out.failure = "the cut graph's complement is no disk";
          return out;
        }
        out.crossings = input_crossings(mesh, out.refined, b);
        return out;
      }
    }
    if (static_cast<int>(out.refined.size()) >= options.max_refinements) {
      out.failure = stuck ? fmt::format("no room for the arc of handle {} of {} after {} "
                                        "subdivisions",
                                        arcs.size() + 1, genus, out.refined.size())
                          : fmt::format("a handle unreachable from the root after {} subdivisions",
                                        out.refined.size());
      // (unreachable only if the root is penned in by curves on all sides)
      return out;
    }
    refine();
  }
}

}  // namespace ricci
