#include "ricci/layout/dirichlet_domain.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <queue>
#include <tuple>

#include "ricci/error.hpp"
#include "ricci/topology/shortest_paths.hpp"

namespace ricci {
namespace {

using Complex = std::complex<double>;

Complex to_complex(const Vec2& p) {
  return {p.x(), p.y()};
}

}  // namespace

DirichletDomain dirichlet_domain(const SurfaceMesh& mesh, const EdgeData<double>& lengths,
                                 Vertex centre, const ShortestPaths* given) {
  if (lengths.size() != static_cast<std::size_t>(mesh.num_edges()))
    throw InvalidInput(
        fmt::format("dirichlet_domain: {} lengths for {} edges", lengths.size(), mesh.num_edges()));
  if (!centre.valid() || centre.idx >= mesh.num_vertices() || mesh.is_isolated(centre))
    throw InvalidInput(
        fmt::format("dirichlet_domain: centre {} is not a vertex with faces", centre.idx));
  if (given && (given->dist.size() != static_cast<std::size_t>(mesh.num_vertices()) ||
                given->dist[static_cast<std::size_t>(centre.idx)] != 0))
    throw InvalidInput(fmt::format(
        "dirichlet_domain: the given shortest paths ({} distances) are not from centre {} of "
        "this mesh ({} vertices)",
        given->dist.size(), centre.idx, mesh.num_vertices()));
  const ShortestPaths own = given ? ShortestPaths{} : shortest_paths(mesh, lengths, {centre});
  const ShortestPaths& from_centre = given ? *given : own;
  auto key = [&](Face f) {
    double d = 0;
    for (Vertex v : mesh.face_vertices(f)) d += from_centre.dist[v.idx];
    return d;
  };
  DirichletDomain out;
  out.cut = EdgeData<char>(static_cast<std::size_t>(mesh.num_edges()), 1);
  // A face's key does not change: it is queued once, when it first touches the disk, and is
  // crossed into by the least edge index among its sides on the disk when it joins.
  enum : char { outside, queued, in_disk };
  std::vector<char> state(static_cast<std::size_t>(mesh.num_faces()), outside);
  using Item = std::pair<double, int>;  // key, face
  std::priority_queue<Item, std::vector<Item>, std::greater<>> front;
  const Halfedge start = mesh.halfedge(centre);
  front.emplace(key(mesh.face(start)), mesh.face(start).idx);
  state[static_cast<std::size_t>(mesh.face(start).idx)] = queued;
  while (!front.empty()) {
    const int fi = front.top().second;
    front.pop();
    const Halfedge h0 = mesh.halfedge(Face(fi));
    const Halfedge sides[3] = {h0, mesh.next(h0), mesh.next(mesh.next(h0))};
    int via = -1;
    for (Halfedge h : sides) {
      const Halfedge t = SurfaceMesh::twin(h);
      if (!mesh.is_boundary(t) && state[static_cast<std::size_t>(mesh.face(t).idx)] == in_disk &&
          (via < 0 || SurfaceMesh::edge(h).idx < via))
        via = SurfaceMesh::edge(h).idx;
    }
    if (via >= 0) out.cut[Edge(via)] = 0;  // the first face has none
    state[static_cast<std::size_t>(fi)] = in_disk;
    for (Halfedge h : sides) {
      const Halfedge t = SurfaceMesh::twin(h);
      if (mesh.is_boundary(t)) continue;
      const Face g = mesh.face(t);
      if (state[static_cast<std::size_t>(g.idx)] != outside) continue;
      state[static_cast<std::size_t>(g.idx)] = queued;
      front.emplace(key(g), g.idx);
    }
  }
  out.layout = layout_hyperbolic(mesh, lengths, out.cut, start);
  for (const Vec2& p : out.layout.corner.raw()) out.min_gap = std::min(out.min_gap, 1 - p.norm());
  if (!(out.min_gap > 0))
    throw InvalidInput(fmt::format(
        "dirichlet_domain: the layout reaches the unit circle (1 - |z| = {:.3g}): the disk "
        "model cannot hold it in double precision",
        out.min_gap));
  auto pairing = [&](Edge e) {
    const Halfedge h = SurfaceMesh::halfedge(e), t = SurfaceMesh::twin(h);
    const Complex f_tail = to_complex(out.layout.corner[mesh.corner(h)]);
    const Complex f_tip = to_complex(out.layout.corner[mesh.corner(mesh.next(h))]);
    const Complex g_tip = to_complex(out.layout.corner[mesh.corner(t)]);
    const Complex g_tail = to_complex(out.layout.corner[mesh.corner(mesh.next(t))]);
    return Mobius(frame(f_tail, f_tip) * inverse_det1(frame(g_tail, g_tip)));
  };
  // Cut edges that only fence off a vertex (dangling branches of the cut) pair nothing: most of
  // the cut (its vertex tree), told apart in parallel; the few others are compared in edge order.
  std::vector<char> pairs(static_cast<std::size_t>(mesh.num_edges()), 0);
  tbb::parallel_for(
      tbb::blocked_range<int>(0, mesh.num_edges(), 8192),
      [&](const tbb::blocked_range<int>& range) {
        for (int i = range.begin(); i != range.end(); ++i) {
          const Edge e(i);
          const Halfedge h = SurfaceMesh::halfedge(e);
          if (!out.cut[e] || mesh.is_boundary(h) || mesh.is_boundary(SurfaceMesh::twin(h)))
            continue;
          pairs[static_cast<std::size_t>(i)] = !same_isometry(pairing(e), Mobius::Identity());
        }
      });
  for (Edge e : mesh.edges()) {
    if (!pairs[static_cast<std::size_t>(e.idx)]) continue;
    const Mobius A = pairing(e);
    bool known = false;
    for (const Mobius& B : out.pairings) known = known || same_isometry(A, B);
    if (known) continue;
    out.pairings.push_back(A);
    out.pairings.push_back(inverse_det1(A));
  }
  return out;
}

namespace {

// The wavefront of placed faces: the faces next to f not yet placed, keyed by how far from 0 the
// edge they are reached by lies (position(h): where tail(h) is placed in face(h)).
using Front = std::priority_queue<std::tuple<double, int, int>,
                                  std::vector<std::tuple<double, int, int>>, std::greater<>>;
template <class Position>
void push_neighbours(const SurfaceMesh& mesh, const std::vector<char>& placed, Face f,
                     Position&& position, Front& front) {
  const Halfedge h0 = mesh.halfedge(f);
  for (Halfedge h : {h0, mesh.next(h0), mesh.next(mesh.next(h0))}) {
    const Halfedge t = SurfaceMesh::twin(h);
    if (mesh.is_boundary(t) || placed[static_cast<std::size_t>(mesh.face(t).idx)]) continue;
    front.emplace(std::max(hyperbolic_distance(position(h), 0),
                           hyperbolic_distance(position(mesh.next(h)), 0)),
                  mesh.face(t).idx, t.idx);
  }
}

// Per corner of the domain's mesh, the deck transformation H with corner = H(reference of its
// vertex), the reference being the vertex's first corner: turning about the vertex, a cut edge
// between two faces is crossed by the isometry matching its two placements.
struct CornerLifts {
  std::vector<Mobius> corner;
  std::vector<Complex> reference;
};

CornerLifts corner_lifts(const DirichletDomain& domain, const SurfaceMesh& mesh) {
  CornerLifts out;
  out.corner.assign(static_cast<std::size_t>(mesh.num_corners()), Mobius::Identity());
  out.reference.assign(static_cast<std::size_t>(mesh.num_vertices()), Complex(0));
  auto at = [&](Halfedge h) { return to_complex(domain.layout.corner[mesh.corner(h)]); };
  for (Vertex v : mesh.vertices()) {
    if (mesh.is_isolated(v)) continue;
    Mobius lift = Mobius::Identity();
    Halfedge prev_out;
    mesh.for_each_outgoing(v, [&](Halfedge h) {
      if (!prev_out.valid()) {
        out.reference[static_cast<std::size_t>(v.idx)] = at(h);
      } else {
        // From face(prev_out) to face(h) across edge(prev(prev_out)) = (v, w).
        const Halfedge crossed = mesh.prev(prev_out);
        if (domain.cut[SurfaceMesh::edge(crossed)]) {
          const Mobius B =
              frame(at(prev_out), at(crossed)) * inverse_det1(frame(at(h), at(mesh.next(h))));
          lift = inverse_det1(B) * lift;
        }
      }
      prev_out = h;
      out.corner[static_cast<std::size_t>(mesh.corner(h).idx)] = lift;
    });
  }
  return out;
}

}  // namespace

DomainPlacement place_in_domain(const DirichletDomain& domain, const SurfaceMesh& domain_mesh,
                                const SurfaceMesh& other) {
  const auto nv = static_cast<std::size_t>(other.num_vertices());
  if (other.num_vertices() != domain_mesh.num_vertices())
    throw InvalidInput(fmt::format("place_in_domain: {} vertices for a domain of {}",
                                   other.num_vertices(), domain_mesh.num_vertices()));
  const CornerLifts lifts = corner_lifts(domain, domain_mesh);
  struct Copy {
    Complex z;
    Mobius lift;
  };
  std::vector<std::vector<Copy>> copies(nv);
  for (Face f : domain_mesh.faces()) {
    const auto vs = domain_mesh.face_vertices(f);
    for (std::size_t k = 0; k < 3; ++k) {
      const std::size_t c = 3 * static_cast<std::size_t>(f.idx) + k;
      const Complex z = to_complex(domain.layout.corner[Corner(static_cast<int>(c))]);
      std::vector<Copy>& list = copies[static_cast<std::size_t>(vs[k].idx)];
      bool known = false;
      for (const Copy& q : list) known = known || std::abs(z - q.z) < 1e-13;
      if (!known) list.push_back({z, lifts.corner[c]});
    }
  }
  for (Vertex v : other.vertices())
    if (!other.is_isolated(v) && copies[static_cast<std::size_t>(v.idx)].empty())
      throw InvalidInput(fmt::format(
          "place_in_domain: vertex {} has faces here but none in the domain's mesh", v.idx));
  std::vector<Mobius> corner_lift;  // per corner of `other`: H with corner = H(reference)
  const auto nf = static_cast<std::size_t>(other.num_faces());
  corner_lift.assign(3 * nf, Mobius::Identity());
  std::vector<Complex> corner(3 * nf);
  // The lift of v nearest both a and b, into corner c.
  auto nearest = [&](Vertex v, Complex a, Complex b, std::size_t c) {
    double best_d = std::numeric_limits<double>::infinity();
    auto consider = [&](Complex q, const Mobius& lift) {
      const double d = hyperbolic_distance(q, a) + hyperbolic_distance(q, b);
      if (d < best_d) {
        best_d = d;
        corner[c] = q;
        corner_lift[c] = lift;
      }
    };
    for (const Copy& q : copies[static_cast<std::size_t>(v.idx)]) {
      consider(q.z, q.lift);
      for (const Mobius& A : domain.pairings) consider(act(A, q.z), A * q.lift);
    }
  };
  std::vector<char> placed(nf, 0);
  auto slot = [&](Face f, Vertex v) {
    const auto vs = other.face_vertices(f);
    return vs[0] == v ? 0 : vs[1] == v ? 1 : 2;
  };
  Front front;
  auto placed_at = [&](Halfedge h) {
    return corner[3 * static_cast<std::size_t>(other.face(h).idx) +
                  static_cast<std::size_t>(slot(other.face(h), other.tail(h)))];
  };
  auto push = [&](Face f) { push_neighbours(other, placed, f, placed_at, front); };
  for (Face first : other.faces()) {
    if (placed[static_cast<std::size_t>(first.idx)]) continue;
    // A component's first face: at its vertex nearest 0.
    const auto vs = other.face_vertices(first);
    std::size_t k0 = 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < 3; ++k)
      for (const Copy& q : copies[static_cast<std::size_t>(vs[k].idx)])
        if (std::abs(q.z) < best) {
          best = std::abs(q.z);
          k0 = k;
          corner[3 * static_cast<std::size_t>(first.idx) + k] = q.z;
          corner_lift[3 * static_cast<std::size_t>(first.idx) + k] = q.lift;
        }
    const Complex z0 = corner[3 * static_cast<std::size_t>(first.idx) + k0];
    for (std::size_t k = 0; k < 3; ++k)
      if (k != k0) nearest(vs[k], z0, z0, 3 * static_cast<std::size_t>(first.idx) + k);
    placed[static_cast<std::size_t>(first.idx)] = 1;
    push(first);
    while (!front.empty()) {
      const auto [d, gi, ti] = front.top();
      front.pop();
      const Face g(gi);
      if (placed[static_cast<std::size_t>(gi)]) continue;
      const Halfedge t(ti), h = SurfaceMesh::twin(t);
      const Face f = other.face(h);
      const Vertex a = other.tail(h), b = other.tip(h);
      const int ka = slot(g, a), kb = slot(g, b), kc = 3 - ka - kb;
      const Complex za =
          corner[3 * static_cast<std::size_t>(f.idx) + static_cast<std::size_t>(slot(f, a))];
      const Complex zb =
          corner[3 * static_cast<std::size_t>(f.idx) + static_cast<std::size_t>(slot(f, b))];
      const std::size_t fa = 3 * static_cast<std::size_t>(f.idx) +
                             static_cast<std::size_t>(slot(f, a)),
                        fb = 3 * static_cast<std::size_t>(f.idx) +
                             static_cast<std::size_t>(slot(f, b)),
                        g0 = 3 * static_cast<std::size_t>(gi);
      corner[g0 + static_cast<std::size_t>(ka)] = za;
      corner[g0 + static_cast<std::size_t>(kb)] = zb;
      corner_lift[g0 + static_cast<std::size_t>(ka)] = corner_lift[fa];
      corner_lift[g0 + static_cast<std::size_t>(kb)] = corner_lift[fb];
      nearest(other.face_vertices(g)[static_cast<std::size_t>(kc)], za, zb,
              g0 + static_cast<std::size_t>(kc));
      placed[static_cast<std::size_t>(gi)] = 1;
      push(g);
    }
  }
  // Vertex frames: the isometries taking 0 to the references.
  DomainPlacement result;
  result.offset.assign(nv, Complex(0));
  std::vector<Mobius> vertex_frame(nv, Mobius::Identity());
  for (std::size_t v = 0; v < nv; ++v) {
    const Complex r = lifts.reference[v];
    const double s = 1 / std::sqrt(1 - std::norm(r));
    vertex_frame[v] << s, s * r, s * std::conj(r), s;
  }
  result.corner_frame.assign(3 * nf, Mobius::Identity());
  result.corner_uv.resize(3 * nf);
  for (Face f : other.faces()) {
    const auto vs = other.face_vertices(f);
    for (std::size_t k = 0; k < 3; ++k) {
      const std::size_t c = 3 * static_cast<std::size_t>(f.idx) + k;
      result.corner_frame[c] = corner_lift[c] * vertex_frame[static_cast<std::size_t>(vs[k].idx)];
      result.corner_uv[c] = Vec2(corner[c].real(), corner[c].imag());
    }
  }
  result.edge_frame.assign(static_cast<std::size_t>(other.num_halfedges()), Mobius::Identity());
  for (Halfedge h : other.halfedges())
    if (!other.is_boundary(h))
      result.edge_frame[static_cast<std::size_t>(h.idx)] =
          inverse_det1(result.corner_frame[static_cast<std::size_t>(other.corner(h).idx)]) *
          result.corner_frame[static_cast<std::size_t>(other.corner(other.next(h)).idx)];
  return result;
}

DomainPlacement place_tracked(const DirichletDomain& domain, const SurfaceMesh& domain_mesh,
                              const EdgeData<double>& lengths, const SurfaceMesh& other,
                              const std::vector<TrackedEdge>& paths) {
  if (paths.size() != static_cast<std::size_t>(other.num_edges()) ||
      other.num_vertices() != domain_mesh.num_vertices())
    throw InvalidInput(fmt::format(
        "place_tracked: {} paths for {} edges, {} vertices for a domain of {}", paths.size(),
        other.num_edges(), other.num_vertices(), domain_mesh.num_vertices()));
  const auto nv = static_cast<std::size_t>(other.num_vertices());
  const auto nf = static_cast<std::size_t>(other.num_faces());
  for (Vertex v : other.vertices())
    if (!other.is_isolated(v) && domain_mesh.is_isolated(v))
      throw InvalidInput(fmt::format(
          "place_tracked: vertex {} has faces here but none in the domain's mesh", v.idx));
  for (const TrackedEdge& p : paths) {
    auto bad = [&](Halfedge h) { return !h.valid() || h.idx >= domain_mesh.num_halfedges(); };
    bool wrong = p.crossings.empty() ? bad(p.along) : bad(p.start) || bad(p.end);
    for (Halfedge h : p.crossings) wrong = wrong || bad(h);
    if (wrong)
      throw InvalidInput("place_tracked: a path names a halfedge the domain's mesh does not have");
  }
  auto at = [&](Halfedge h) { return to_complex(domain.layout.corner[domain_mesh.corner(h)]); };
  // Vertex v's frame: the placement of face(r_v) with v at 0, r_v = domain_mesh.halfedge(v).
  DomainPlacement out;
  out.offset.assign(nv, Complex(0));
  out.edge_frame.assign(static_cast<std::size_t>(other.num_halfedges()), Mobius::Identity());
  for (std::size_t e = 0; e < paths.size(); ++e) {
    const TrackedEdge& p = paths[e];
    const Halfedge ra = domain_mesh.halfedge(p.from), rb = domain_mesh.halfedge(p.to);
    const MobiusL G =
        p.crossings.empty()
            ? develop_path(domain_mesh, lengths, ra, p.along, {}, domain_mesh.next(p.along), rb)
            : develop_path(domain_mesh, lengths, ra, p.start, p.crossings, p.end, rb);
    const Halfedge h = SurfaceMesh::halfedge(Edge(static_cast<int>(e)));
    out.edge_frame[static_cast<std::size_t>(h.idx)] = G.cast<Complex>();
    out.edge_frame[static_cast<std::size_t>(SurfaceMesh::twin(h).idx)] =
        inverse_det1(G).cast<Complex>();
  }
  for (Face f : other.faces()) {  // the three frames of a face compose to the identity
    const Halfedge h0 = other.halfedge(f), h1 = other.next(h0), h2 = other.next(h1);
    const Mobius P = out.edge_frame[static_cast<std::size_t>(h0.idx)] *
                     out.edge_frame[static_cast<std::size_t>(h1.idx)] *
                     out.edge_frame[static_cast<std::size_t>(h2.idx)];
    out.open_faces += !same_isometry(P, Mobius::Identity(), 1e-6);
  }
  out.corner_frame.assign(3 * nf, Mobius::Identity());
  std::vector<char> placed(nf, 0);
  auto frame_of = [&](Halfedge h) -> Mobius& {  // of tail(h)'s corner in face(h)
    return out.corner_frame[static_cast<std::size_t>(other.corner(h).idx)];
  };
  auto position = [&](Halfedge h) { return act(frame_of(h), Complex(0)); };
  Front front;
  auto push = [&](Face f) { push_neighbours(other, placed, f, position, front); };
  auto edge = [&](Halfedge h) { return out.edge_frame[static_cast<std::size_t>(h.idx)]; };
  for (Face first : other.faces()) {
    if (placed[static_cast<std::size_t>(first.idx)]) continue;
    // A component's first face: its first vertex's frame as the domain lays it out.
    const Halfedge h0 = other.halfedge(first), h1 = other.next(h0), h2 = other.next(h1);
    const Halfedge r = domain_mesh.halfedge(other.tail(h0));
    frame_of(h0) = frame(at(r), at(domain_mesh.next(r)));
    frame_of(h1) = frame_of(h0) * edge(h0);
    frame_of(h2) = frame_of(h1) * edge(h1);
    placed[static_cast<std::size_t>(first.idx)] = 1;
    push(first);
    while (!front.empty()) {
      const int gi = std::get<1>(front.top()), ti = std::get<2>(front.top());
      front.pop();
      if (placed[static_cast<std::size_t>(gi)]) continue;
      // Face g across t from the placed face of twin(t) (a -> b there, b -> a here).
      const Halfedge t(ti), h = SurfaceMesh::twin(t), n = other.next(t);
      frame_of(t) = frame_of(other.next(h));  // b
      frame_of(n) = frame_of(h);              // a
      frame_of(other.next(n)) = frame_of(n) * edge(n);
      placed[static_cast<std::size_t>(gi)] = 1;
      push(Face(gi));
    }
  }
  out.corner_uv.resize(3 * nf);
  for (Face f : other.faces()) {
    const Halfedge h0 = other.halfedge(f);
    for (Halfedge h : {h0, other.next(h0), other.next(other.next(h0))}) {
      const Complex z = position(h);
      out.corner_uv[static_cast<std::size_t>(other.corner(h).idx)] = Vec2(z.real(), z.imag());
    }
  }
  return out;
}

}  // namespace ricci
