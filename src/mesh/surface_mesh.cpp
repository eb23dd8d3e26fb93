#include "ricci/mesh/surface_mesh.hpp"

#include <fmt/format.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <functional>
#include <string>

#include "edge_table.hpp"
#include "ricci/error.hpp"

namespace ricci {
namespace {

std::string format_pairs(const std::vector<std::array<int, 2>>& pairs, std::size_t max_shown = 10) {
  std::string out;
  for (std::size_t i = 0; i < std::min(pairs.size(), max_shown); ++i)
    out += fmt::format("{}({},{})", i ? ", " : "", pairs[i][0], pairs[i][1]);
  if (pairs.size() > max_shown) out += fmt::format(" (and {} more)", pairs.size() - max_shown);
  return out;
}

}  // namespace

SurfaceMesh::SurfaceMesh(int num_vertices, std::span<const Triangle> faces) {
  const int nf = static_cast<int>(faces.size());
  std::vector<int> bad_faces;
  for (int f = 0; f < nf; ++f)
    if (!detail::face_is_proper(faces[f], num_vertices)) bad_faces.push_back(f);
  if (!bad_faces.empty())
    throw TopologyError(fmt::format(
        "SurfaceMesh: {} faces have an index outside [0, {}) or repeat a vertex: faces {}",
        bad_faces.size(), num_vertices, format_indices(bad_faces)));

  const detail::EdgeTable table = detail::build_edge_table(num_vertices, faces);
  const int ne = table.num_edges();
  // The loops over edges, faces and vertices below run in parallel (their scattered accesses
  // dominate the construction); each writes only its own elements' entries, and the lists of
  // offending elements are gathered in index order afterwards, so the mesh and the messages do
  // not depend on the number of threads.
  auto bad_edge = [&](int e) {
    const auto sides = table.sides_of(e);
    return sides.size() > 2 || (sides.size() == 2 && detail::side_tail(faces, sides[0]) ==
                                                         detail::side_tail(faces, sides[1]));
  };
  const bool any_bad_edge = tbb::parallel_reduce(
      tbb::blocked_range<int>(0, ne, 8192), false,
      [&](const tbb::blocked_range<int>& r, bool found) {
        for (int e = r.begin(); e != r.end() && !found; ++e) found = bad_edge(e);
        return found;
      },
      std::logical_or<>());
  std::vector<std::array<int, 2>> nonmanifold_edges, misoriented_edges;
  for (int e = 0; any_bad_edge && e < ne; ++e) {
    if (!bad_edge(e)) continue;
    (table.num_sides(e) > 2 ? nonmanifold_edges : misoriented_edges).push_back(table.edges[e]);
  }
  if (!nonmanifold_edges.empty() || !misoriented_edges.empty()) {
    std::string msg = "SurfaceMesh: not an oriented manifold:";
    if (!nonmanifold_edges.empty())
      msg += fmt::format(" {} non-manifold edges (more than two faces), as vertex pairs: {};",
                         nonmanifold_edges.size(), format_pairs(nonmanifold_edges));
    if (!misoriented_edges.empty())
      msg += fmt::format(
          " {} edges where two faces disagree on orientation, as vertex pairs: {} (ricci repair "
          "reorients consistently where the surface is orientable);",
          misoriented_edges.size(), format_pairs(misoriented_edges));
    msg.pop_back();
    throw TopologyError(msg);
  }

  const int nh = 2 * ne;
  next_.assign(nh, -1);
  tail_.assign(nh, -1);
  face_.assign(nh, -1);
  corner_slot_.assign(nh, 0);
  face_halfedge_.assign(nf, -1);
  vertex_halfedge_.assign(num_vertices, -1);

  std::vector<int> side_halfedge(3 * static_cast<std::size_t>(nf));
  tbb::parallel_for(tbb::blocked_range<int>(0, ne, 8192), [&](const tbb::blocked_range<int>& r) {
    for (int e = r.begin(); e != r.end(); ++e) {
      const auto sides = table.sides_of(e);
      for (std::size_t i = 0; i < sides.size(); ++i) {
        const int h = 2 * e + static_cast<int>(i), s = sides[i];
        side_halfedge[s] = h;
        tail_[h] = detail::side_tail(faces, s);
        face_[h] = s / 3;
        corner_slot_[h] = static_cast<std::int8_t>(s % 3);
      }
      if (sides.size() == 1) tail_[2 * e + 1] = faces[sides[0] / 3][(sides[0] % 3 + 1) % 3];
    }
  });
  tbb::parallel_for(tbb::blocked_range<int>(0, nf, 8192), [&](const tbb::blocked_range<int>& r) {
    for (int f = r.begin(); f != r.end(); ++f) {
      for (int k = 0; k < 3; ++k)
        next_[side_halfedge[3 * f + k]] = side_halfedge[3 * f + (k + 1) % 3];
      face_halfedge_[f] = side_halfedge[3 * f];
    }
  });
  // Each vertex's first outgoing halfedge in face order (boundary vertices get theirs below).
  for (int s = 0; s < 3 * nf; ++s) {
    const int h = side_halfedge[s];
    if (vertex_halfedge_[tail_[h]] < 0) vertex_halfedge_[tail_[h]] = h;
  }

  const std::vector<int> pinched = link_boundary();

  // Every face around a vertex must be reached by its orbit, else the faces form several fans.
  std::vector<int> fans_missed;
  if (pinched.empty()) {
    std::vector<int> corners_at(num_vertices, 0);
    for (const Triangle& t : faces)
      for (int v : t) ++corners_at[v];
    std::vector<char> missed(static_cast<std::size_t>(num_vertices), 0);
    tbb::parallel_for(
        tbb::blocked_range<int>(0, num_vertices, 8192), [&](const tbb::blocked_range<int>& r) {
          for (int v = r.begin(); v != r.end(); ++v) {
            int seen = 0;
            for_each_outgoing(Vertex(v), [&](Halfedge h) { seen += face_[h.idx] >= 0; });
            missed[v] = seen != corners_at[v];
          }
        });
    for (int v = 0; v < num_vertices; ++v)
      if (missed[v]) fans_missed.push_back(v);
  }
  if (!pinched.empty() || !fans_missed.empty()) {
    const std::vector<int>& bad = pinched.empty() ? fans_missed : pinched;
    throw TopologyError(fmt::format(
        "SurfaceMesh: {} non-manifold vertices (the faces around them form more than one fan): "
        "vertices {} (ricci repair splits them)",
        bad.size(), format_indices(bad)));
  }
}

bool SurfaceMesh::flip(Edge e) {
  const int h = 2 * e.idx, t = h + 1;
  const int f = face_[h], g = face_[t];
  if (f < 0 || g < 0 || f == g) return false;
  const int a1 = next_[h], a2 = next_[a1];  // j -> k, k -> i
  const int b1 = next_[t], b2 = next_[b1];  // i -> l, l -> j
  const int i = tail_[h], j = tail_[t];
  if (vertex_halfedge_[i] == h) vertex_halfedge_[i] = b1;
  if (vertex_halfedge_[j] == t) vertex_halfedge_[j] = a1;
  tail_[h] = tail_[b2];  // l
  tail_[t] = tail_[a2];  // k
  auto link = [this](int x, int y, int z, int face) {
    next_[x] = y, next_[y] = z, next_[z] = x;
    face_[x] = face_[y] = face_[z] = face;
    corner_slot_[x] = 0, corner_slot_[y] = 1, corner_slot_[z] = 2;
    face_halfedge_[face] = x;
  };
  link(h, a2, b1, f);  // (l, k, i)
  link(t, b2, a1, g);  // (k, l, j)
  as_constructed_ = false;
  return true;
}

SurfaceMesh SurfaceMesh::without_faces(std::span<const char> removed) const {
  const int nf = num_faces(), nh = num_halfedges(), nv = num_vertices();
  if (removed.size() != static_cast<std::size_t>(nf))
    throw InvalidInput(
        fmt::format("SurfaceMesh::without_faces: {} flags for {} faces", removed.size(), nf));
  // New face and edge numbers: ranks among the kept ones.
  std::vector<int> face_map(static_cast<std::size_t>(nf), -1);
  int nf2 = 0;
  for (int f = 0; f < nf; ++f)
    if (!removed[f]) face_map[f] = nf2++;
  auto kept = [&](int h) { return face_[h] >= 0 && !removed[face_[h]]; };
  // New halfedges: the kept interior ones of edge e (in index order, as the construction orders
  // an edge's sides by face) become 2e' and 2e' + 1; an edge with one kept side gets a boundary
  // halfedge 2e' + 1 (its face_ set below).
  std::vector<int> half_map(static_cast<std::size_t>(nh), -1);
  int ne2 = 0;
  for (int e = 0; e < nh / 2; ++e) {
    const bool k0 = kept(2 * e), k1 = kept(2 * e + 1);
    if (!k0 && !k1) continue;
    if (k0) half_map[2 * e] = 2 * ne2;
    if (k1) half_map[2 * e + 1] = 2 * ne2 + (k0 ? 1 : 0);
    ++ne2;
  }
  SurfaceMesh out;
  out.as_constructed_ = as_constructed_;  // the construction's result only from one as constructed
  const int nh2 = 2 * ne2;
  out.next_.assign(static_cast<std::size_t>(nh2), -1);
  out.tail_.assign(static_cast<std::size_t>(nh2), -1);
  out.face_.assign(static_cast<std::size_t>(nh2), -1);
  out.corner_slot_.assign(static_cast<std::size_t>(nh2), 0);
  out.face_halfedge_.assign(static_cast<std::size_t>(nf2), -1);
  out.vertex_halfedge_.assign(static_cast<std::size_t>(nv), -1);
  for (int h = 0; h < nh; ++h) {
    const int g = half_map[h];
    if (g < 0) continue;
    out.tail_[g] = tail_[h];
    out.face_[g] = face_map[face_[h]];
    out.corner_slot_[g] = corner_slot_[h];
    out.next_[g] = half_map[next_[h]];
    if (!kept(h ^ 1)) out.tail_[g ^ 1] = tail_[h ^ 1];  // the new boundary halfedge
  }
  for (int f = 0; f < nf; ++f)
    if (face_map[f] >= 0) out.face_halfedge_[face_map[f]] = half_map[face_halfedge_[f]];
  // A vertex whose outgoing halfedge went (or was on the boundary) is on the boundary now, or
  // isolated: the boundary pass below sets it. The others keep theirs (as constructed: the first
  // in face order, which the removal does not change).
  for (int v = 0; v < nv; ++v) {
    const int h = vertex_halfedge_[v];
    if (h >= 0 && kept(h)) out.vertex_halfedge_[v] = half_map[h];
  }
  // Boundary halfedges, as the constructor links them.
  const std::vector<int> pinched = out.link_boundary();
  if (!pinched.empty())
    throw TopologyError(fmt::format(
        "SurfaceMesh::without_faces: the removal pinches {} vertices (their remaining faces form "
        "more than one fan): vertices {}",
        pinched.size(), format_indices(pinched)));
  return out;
}

std::vector<int> SurfaceMesh::link_boundary() {
  const int nh = num_halfedges();
  std::vector<int> boundary_out(static_cast<std::size_t>(num_vertices()), -1), pinched;
  for (int h = 0; h < nh; ++h) {
    if (face_[h] >= 0) continue;
    int& slot = boundary_out[static_cast<std::size_t>(tail_[h])];
    if (slot >= 0) pinched.push_back(tail_[h]);
    slot = h;
  }
  if (!pinched.empty()) {
    std::sort(pinched.begin(), pinched.end());
    pinched.erase(std::unique(pinched.begin(), pinched.end()), pinched.end());
    return pinched;
  }
  for (int h = 0; h < nh; ++h) {
    if (face_[h] >= 0) continue;
    const int hn = boundary_out[static_cast<std::size_t>(tail_[h ^ 1])];
    next_[h] = hn;
    face_[hn] = -2 - h;  // hn's predecessor (a boundary halfedge's face_ is negative)
    vertex_halfedge_[tail_[h]] = h;
  }
  return {};
}

Halfedge SurfaceMesh::halfedge(Vertex a, Vertex b) const {
  Halfedge found;
  for_each_outgoing(a, [&](Halfedge h) {
    if (tip(h) == b) found = h;
  });
  return found;
}

int SurfaceMesh::degree(Vertex v) const {
  int d = 0;
  for_each_outgoing(v, [&](Halfedge) { ++d; });
  return d;
}

std::array<Vertex, 3> SurfaceMesh::face_vertices(Face f) const {
  const int h0 = face_halfedge_[f.idx], h1 = next_[h0], h2 = next_[h1];
  return {Vertex(tail_[h0]), Vertex(tail_[h1]), Vertex(tail_[h2])};
}

std::vector<Triangle> SurfaceMesh::triangles() const {
  std::vector<Triangle> out(face_halfedge_.size());
  for (std::size_t f = 0; f < out.size(); ++f) {
    const int h0 = face_halfedge_[f], h1 = next_[h0], h2 = next_[h1];
    out[f] = {tail_[h0], tail_[h1], tail_[h2]};
  }
  return out;
}

Halfedge SurfaceMesh::halfedge(Corner c) const {
  int h = face_halfedge_[c.idx / 3];
  for (int k = c.idx % 3; k > 0; --k) h = next_[h];
  return Halfedge(h);
}

std::vector<BoundaryLoop> SurfaceMesh::boundary_loops() const {
  std::vector<BoundaryLoop> loops;
  std::vector<char> visited(next_.size(), 0);
  for (int h = 0; h < num_halfedges(); ++h) {
    if (face_[h] >= 0 || visited[h]) continue;
    // Walking the boundary cycle backwards and taking twins gives the interior halfedges along
    // the boundary with the surface on their left.
    BoundaryLoop loop;
    int b = h;
    do {
      visited[b] = 1;
      const int inner = b ^ 1;
      loop.halfedges.push_back(Halfedge(inner));
      loop.vertices.push_back(Vertex(tail_[inner]));
      b = prev_index(b);
    } while (b != h);
    loops.push_back(std::move(loop));
  }
  return loops;
}

int SurfaceMesh::num_boundary_loops() const {
  return static_cast<int>(boundary_loops().size());
}

VertexData<int> SurfaceMesh::vertex_components(int* num_components) const {
  detail::UnionFind uf(num_vertices());
  for (int h = 0; h < num_halfedges(); h += 2) uf.unite(tail_[h], tail_[h + 1]);
  VertexData<int> id(static_cast<std::size_t>(num_vertices()), -1);
  std::vector<int> root_id(static_cast<std::size_t>(num_vertices()), -1);
  int count = 0;
  // Number components by their smallest face, so ids do not depend on vertex numbering.
  for (int f = 0; f < num_faces(); ++f) {
    const int r = uf.find(tail_[face_halfedge_[f]]);
    if (root_id[r] < 0) root_id[r] = count++;
  }
  for (int v = 0; v < num_vertices(); ++v)
    if (vertex_halfedge_[v] >= 0) id[Vertex(v)] = root_id[uf.find(v)];
  if (num_components) *num_components = count;
  return id;
}

std::vector<ComponentTopology> SurfaceMesh::component_topology() const {
  int count = 0;
  const VertexData<int> comp = vertex_components(&count);
  std::vector<ComponentTopology> topo(static_cast<std::size_t>(count));
  for (int v = 0; v < num_vertices(); ++v)
    if (comp[Vertex(v)] >= 0) ++topo[comp[Vertex(v)]].vertices;
  for (int h = 0; h < num_halfedges(); h += 2) ++topo[comp[Vertex(tail_[h])]].edges;
  for (int f = 0; f < num_faces(); ++f) ++topo[comp[Vertex(tail_[face_halfedge_[f]])]].faces;
  for (const BoundaryLoop& loop : boundary_loops()) ++topo[comp[loop.vertices.front()]].boundaries;
  for (ComponentTopology& t : topo) {
    t.euler = t.vertices - t.edges + t.faces;
    t.genus = (2 - t.euler - t.boundaries) / 2;
  }
  return topo;
}

int SurfaceMesh::euler_characteristic() const {
  int referenced = 0;
  for (int v = 0; v < num_vertices(); ++v) referenced += vertex_halfedge_[v] >= 0;
  return referenced - num_edges() + num_faces();
}

}  // namespace ricci
