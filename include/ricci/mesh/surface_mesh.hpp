// SurfaceMesh: the connectivity of an oriented triangulated 2-manifold with boundary, as a compact
// index-based halfedge structure (after geometry-central and pmp-library).
//
// Storage is a handful of int arrays. Edge e owns halfedges 2e and 2e+1, so twin(h) = h ^ 1 needs
// no storage. Interior halfedge h runs from tail(h) to tip(h) with face(h) on its left; boundary
// halfedges (face invalid) are the twins of interior halfedges on the boundary and are linked by
// next/prev into one cycle per boundary loop, with the hole on their left. Corners are numbered
// 3f + k: corner k of face f sits at the face's k-th input vertex, whose outgoing interior
// halfedge in f is halfedge(Corner{3f+k}). Vertex v's halfedge is its outgoing boundary halfedge
// when v is on the boundary.
// Vertices without faces ("unreferenced") are allowed: they have no halfedge, belong to no
// component and are ignored by every count below except num_vertices().
//
// Geometry is not stored here: positions, lengths and intrinsic triangulations live beside it.
// All queries are O(1) except where noted.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "ricci/mesh/triangle_mesh.hpp"

namespace ricci {

// A typed index. Different element types do not convert into each other, so a vertex index cannot
// be passed where a face index is expected.
template <class Tag>
struct Handle {
  int idx = -1;
  constexpr Handle() = default;
  constexpr explicit Handle(int i) : idx(i) {}
  constexpr bool valid() const { return idx >= 0; }
  friend constexpr bool operator==(Handle a, Handle b) { return a.idx == b.idx; }
  friend constexpr auto operator<=>(Handle a, Handle b) { return a.idx <=> b.idx; }
};
using Vertex = Handle<struct VertexTag>;
using Halfedge = Handle<struct HalfedgeTag>;
using Edge = Handle<struct EdgeTag>;
using Face = Handle<struct FaceTag>;
using Corner = Handle<struct CornerTag>;

// Per-element data indexed by one handle type: VertexData<double> u(mesh) holds one double per
// vertex. A thin wrapper over std::vector; raw() exposes it for linear algebra and bindings.
template <class H, class T>
class MeshData {
 public:
  MeshData() = default;
  explicit MeshData(std::size_t n, const T& value = T{}) : data_(n, value) {}
  T& operator[](H h) { return data_[static_cast<std::size_t>(h.idx)]; }
  const T& operator[](H h) const { return data_[static_cast<std::size_t>(h.idx)]; }
  std::size_t size() const { return data_.size(); }
  std::vector<T>& raw() { return data_; }
  const std::vector<T>& raw() const { return data_; }

 private:
  std::vector<T> data_;
};
template <class T>
using VertexData = MeshData<Vertex, T>;
template <class T>
using HalfedgeData = MeshData<Halfedge, T>;
template <class T>
using EdgeData = MeshData<Edge, T>;
template <class T>
using FaceData = MeshData<Face, T>;
template <class T>
using CornerData = MeshData<Corner, T>;

// Range over all handles 0..n-1 of one type: for (Vertex v : mesh.vertices()).
template <class H>
class HandleRange {
 public:
  struct Iterator {
    int i;
    H operator*() const { return H(i); }
    Iterator& operator++() {
      ++i;
      return *this;
    }
    bool operator==(const Iterator&) const = default;
  };
  explicit HandleRange(int n) : n_(n) {}
  Iterator begin() const { return {0}; }
  Iterator end() const { return {n_}; }
  int size() const { return n_; }

 private:
  int n_;
};

// One boundary loop, walked with the surface on the left (counter-clockwise around the outer
// boundary of a planar disk). halfedges[i] is the interior halfedge from vertices[i] to
// vertices[i + 1].
struct BoundaryLoop {
  std::vector<Vertex> vertices;
  std::vector<Halfedge> halfedges;
};

// Topology of one connected component (unreferenced vertices excluded).
struct ComponentTopology {
  int vertices = 0, edges = 0, faces = 0, boundaries = 0;
  int euler = 0;  // V - E + F
  int genus = 0;  // (2 - euler - boundaries) / 2
};

class SurfaceMesh {
 public:
  SurfaceMesh() = default;

  // Builds the connectivity of `faces` over `num_vertices` vertices (0-based).
  // Preconditions, all checked: every index in [0, num_vertices); no face repeats a vertex; every
  // edge has one or two faces, and two faces sharing an edge traverse it in opposite directions
  // (consistent orientation); the faces around every vertex form a single fan.
  // Throws TopologyError naming each violated condition with up to 10 offending faces, edges
  // (as vertex pairs) or vertices. O(faces) time and memory.
  SurfaceMesh(int num_vertices, std::span<const Triangle> faces);
  explicit SurfaceMesh(const TriangleMesh& mesh)
      : SurfaceMesh(mesh.num_vertices(), mesh.triangles) {}

  int num_vertices() const { return static_cast<int>(vertex_halfedge_.size()); }
  int num_halfedges() const { return static_cast<int>(next_.size()); }
  int num_edges() const { return num_halfedges() / 2; }
  int num_faces() const { return static_cast<int>(face_halfedge_.size()); }
  int num_corners() const { return 3 * num_faces(); }

  HandleRange<Vertex> vertices() const { return HandleRange<Vertex>(num_vertices()); }
  HandleRange<Halfedge> halfedges() const { return HandleRange<Halfedge>(num_halfedges()); }
  HandleRange<Edge> edges() const { return HandleRange<Edge>(num_edges()); }
  HandleRange<Face> faces() const { return HandleRange<Face>(num_faces()); }
  HandleRange<Corner> corners() const { return HandleRange<Corner>(num_corners()); }

  // Halfedge navigation.
  static Halfedge twin(Halfedge h) { return Halfedge(h.idx ^ 1); }
  Halfedge next(Halfedge h) const { return Halfedge(next_[h.idx]); }
  // O(1): next(next(h)) inside a (triangular) face; along the boundary, stored in face_.
  Halfedge prev(Halfedge h) const { return Halfedge(prev_index(h.idx)); }
  Vertex tail(Halfedge h) const { return Vertex(tail_[h.idx]); }
  Vertex tip(Halfedge h) const { return Vertex(tail_[h.idx ^ 1]); }
  Face face(Halfedge h) const { return Face(face_[h.idx] < 0 ? -1 : face_[h.idx]); }
  static Edge edge(Halfedge h) { return Edge(h.idx >> 1); }
  bool is_boundary(Halfedge h) const { return face_[h.idx] < 0; }
  // Corner at the tail of interior halfedge h (invalid for boundary halfedges).
  Corner corner(Halfedge h) const {
    return face_[h.idx] < 0 ? Corner() : Corner(3 * face_[h.idx] + corner_slot_[h.idx]);
  }

  static Halfedge halfedge(Edge e) { return Halfedge(2 * e.idx); }
  bool is_boundary(Edge e) const {
    return is_boundary(Halfedge(2 * e.idx)) || is_boundary(Halfedge(2 * e.idx + 1));
  }

  // Outgoing halfedge of v; the boundary one when v is on the boundary; invalid if unreferenced.
  Halfedge halfedge(Vertex v) const { return Halfedge(vertex_halfedge_[v.idx]); }
  bool is_boundary(Vertex v) const {
    const int h = vertex_halfedge_[v.idx];
    return h >= 0 && face_[h] < 0;
  }
  bool is_isolated(Vertex v) const { return vertex_halfedge_[v.idx] < 0; }
  int degree(Vertex v) const;  // number of incident edges; O(degree)
  // The halfedge from a to b, or an invalid one when no edge joins them (after flips, with
  // several, the last in a's orbit). O(degree of a).
  Halfedge halfedge(Vertex a, Vertex b) const;

  // The interior halfedge from corner 0 of f to corner 1, and the face's vertices in input order.
  Halfedge halfedge(Face f) const { return Halfedge(face_halfedge_[f.idx]); }
  std::array<Vertex, 3> face_vertices(Face f) const;
  // Every face's vertices, face by face: the construction's face list (before any flip). O(F).
  std::vector<Triangle> triangles() const;
  Halfedge halfedge(Corner c) const;
  Vertex vertex(Corner c) const { return tail(halfedge(c)); }
  static Face face(Corner c) { return Face(c.idx / 3); }

  // Counter-clockwise orbit of the outgoing halfedges of v; f(Halfedge) is called once for each.
  // For a boundary vertex the orbit sweeps its faces counter-clockwise, from the interior halfedge
  // along the boundary to the boundary halfedge, which comes last.
  template <class F>
  void for_each_outgoing(Vertex v, F&& f) const {
    int start = vertex_halfedge_[v.idx];
    if (start < 0) return;
    if (face_[start] < 0) start = prev_index(start) ^ 1;
    int h = start;
    do {
      f(Halfedge(h));
      h = prev_index(h) ^ 1;
    } while (h != start);
  }

  // Intrinsic edge flip: the edge between faces (i, j, k) and (j, i, l) becomes (k, l); the two
  // faces become (l, k, i) and (k, l, j), keeping their indices. Returns false, changing nothing,
  // for a boundary edge or an edge with the same face on both sides. Flips can create loops and
  // multiple edges between two vertices (intrinsic triangulations allow both), so the
  // construction's preconditions need not hold afterwards; corner k of a face is then simply its
  // k-th halfedge from halfedge(f). O(1).
  bool flip(Edge e);

  // True when the mesh is, handle for handle, what SurfaceMesh(num_vertices(), triangles())
  // builds: as constructed, copied, or made by without_faces from such a mesh, and no edge
  // flipped since. Rebuilding it from its face list then gives it back exactly.
  bool as_constructed() const { return as_constructed_; }

  // The mesh without the faces f where removed[f] != 0 (removed.size() == num_faces()), over the
  // same vertices: the kept faces keep their order, edges left without a face go, and vertices
  // left without a face become isolated. On a mesh as constructed (no flips since) the result is
  // the one SurfaceMesh(num_vertices(), kept faces) builds, handle for handle, in O(V + F) time
  // without its edge table (a disk map's punctured mesh at 1M faces: 0.3 s -> a few hundredths).
  // Throws TopologyError, naming the vertices, where the removal pinches a vertex (its remaining
  // faces form more than one fan), and InvalidInput for a wrong-sized `removed`.
  SurfaceMesh without_faces(std::span<const char> removed) const;

  // Whole-mesh queries; each is O(V + F) and computed on call.
  std::vector<BoundaryLoop> boundary_loops() const;  // ordered by their smallest halfedge index
  int num_boundary_loops() const;
  // Component id per vertex (-1 for unreferenced vertices), ids numbered by smallest face.
  VertexData<int> vertex_components(int* num_components = nullptr) const;
  std::vector<ComponentTopology> component_topology() const;
  int euler_characteristic() const;  // V - E + F over referenced vertices

 private:
  // Links the boundary halfedges (face_ < 0, tails set) into their loops: next_, the predecessor
  // in face_, and each boundary vertex's outgoing halfedge. Each boundary vertex must have exactly
  // one outgoing boundary halfedge, else two boundary fans meet there: returns those pinched
  // vertices (ascending, distinct), linking nothing, or an empty list.
  std::vector<int> link_boundary();

  // The halfedge before h: in a face, whose three halfedges form a cycle, next(next(h)); a
  // boundary halfedge stores its predecessor along the boundary as face_[h] = -2 - prev (no prev
  // array: 12 bytes per face less).
  int prev_index(int h) const {
    const int f = face_[h];
    return f >= 0 ? next_[next_[h]] : -2 - f;
  }

  std::vector<int> next_, tail_, face_;   // face_: the face, or -2 - prev for boundary halfedges
  std::vector<std::int8_t> corner_slot_;  // k in corner 3f + k, per interior halfedge
  std::vector<int> vertex_halfedge_, face_halfedge_;
  bool as_constructed_ = true;
};

}  // namespace ricci
