#include "ricci/mesh/surface_mesh.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <optional>
#include <set>

#include "fixtures.hpp"
#include "ricci/error.hpp"
#include "same_handles.hpp"

namespace ricci {
namespace {

// The halfedge invariants every query relies on.
void expect_consistent(const SurfaceMesh& m, const std::vector<Triangle>& faces) {
  for (Halfedge h : m.halfedges()) {
    ASSERT_EQ(m.prev(m.next(h)), h);
    ASSERT_EQ(SurfaceMesh::twin(SurfaceMesh::twin(h)), h);
    ASSERT_EQ(m.tip(h), m.tail(m.next(h)));
    ASSERT_NE(m.tail(h), m.tip(h));
    ASSERT_FALSE(m.is_boundary(h) && m.is_boundary(SurfaceMesh::twin(h)));
    ASSERT_EQ(m.next(m.prev(h)), h);
    // A boundary halfedge keeps its predecessor where its face would be: face() stays invalid.
    ASSERT_EQ(m.face(h).valid(), !m.is_boundary(h));
    ASSERT_EQ(m.corner(h).valid(), !m.is_boundary(h));
    if (!m.is_boundary(h)) {
      ASSERT_EQ(m.next(m.next(m.next(h))), h);
      ASSERT_EQ(m.face(m.next(h)), m.face(h));
      ASSERT_EQ(m.halfedge(m.corner(h)), h);
    }
  }
  EXPECT_EQ(m.triangles(), faces);
  for (Face f : m.faces()) {
    const auto vs = m.face_vertices(f);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(vs[k].idx, faces[f.idx][k]);
      EXPECT_EQ(m.vertex(Corner(3 * f.idx + k)).idx, faces[f.idx][k]);
    }
  }
  for (Vertex v : m.vertices()) {
    int count = 0;
    m.for_each_outgoing(v, [&](Halfedge h) {
      EXPECT_EQ(m.tail(h), v);
      ++count;
    });
    EXPECT_EQ(count, m.degree(v));
  }
}

// halfedge(a, b): every halfedge is found from its two ends, in either direction its twin, and
// vertices without an edge between them give an invalid handle.
TEST(SurfaceMesh, HalfedgeBetweenTwoVertices) {
  for (const TriangleMesh& input : {test::grid(4, 3), test::torus(6, 5)}) {
    const SurfaceMesh m(input);
    for (Halfedge h : m.halfedges()) {
      ASSERT_EQ(m.halfedge(m.tail(h), m.tip(h)), h);
      ASSERT_EQ(m.halfedge(m.tip(h), m.tail(h)), SurfaceMesh::twin(h));
    }
    int absent = 0;
    for (Vertex a : m.vertices())
      for (Vertex b : m.vertices()) {
        bool adjacent = false;
        m.for_each_outgoing(a, [&](Halfedge h) { adjacent = adjacent || m.tip(h) == b; });
        if (adjacent) continue;
        EXPECT_FALSE(m.halfedge(a, b).valid()) << a.idx << " " << b.idx;
        ++absent;
      }
    EXPECT_GT(absent, 0);
  }
}

TEST(SurfaceMesh, TetrahedronIsAClosedSphere) {
  const TriangleMesh t = test::tetrahedron();
  const SurfaceMesh m(t);
  expect_consistent(m, t.triangles);
  EXPECT_EQ(m.num_vertices(), 4);
  EXPECT_EQ(m.num_edges(), 6);
  EXPECT_EQ(m.num_faces(), 4);
  EXPECT_EQ(m.num_boundary_loops(), 0);
  EXPECT_EQ(m.euler_characteristic(), 2);
  const auto topo = m.component_topology();
  ASSERT_EQ(topo.size(), 1u);
  EXPECT_EQ(topo[0].genus, 0);
  for (Vertex v : m.vertices()) EXPECT_EQ(m.degree(v), 3);
}

TEST(SurfaceMesh, GridBoundaryLoopRunsCounterClockwise) {
  const TriangleMesh g = test::grid(4, 3);
  const SurfaceMesh m(g);
  expect_consistent(m, g.triangles);
  const auto loops = m.boundary_loops();
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(loops[0].vertices.size(), 14u);  // 2 * (4 + 3)
  // Surface on the left: the shoelace area of the loop is the grid's area, positive.
  double area2 = 0;
  const auto& vs = loops[0].vertices;
  for (std::size_t i = 0; i < vs.size(); ++i) {
    const Vec3& a = g.positions[vs[i].idx];
    const Vec3& b = g.positions[vs[(i + 1) % vs.size()].idx];
    area2 += a.x() * b.y() - a.y() * b.x();
    EXPECT_EQ(m.tail(loops[0].halfedges[i]), vs[i]);
    EXPECT_EQ(m.tip(loops[0].halfedges[i]), vs[(i + 1) % vs.size()]);
    EXPECT_TRUE(m.is_boundary(SurfaceMesh::twin(loops[0].halfedges[i])));
  }
  EXPECT_NEAR(area2 / 2, 1.0, 1e-15);
  EXPECT_EQ(m.component_topology()[0].genus, 0);
  EXPECT_EQ(m.euler_characteristic(), 1);
}

TEST(SurfaceMesh, OrbitIsCounterClockwiseAndEndsAtBoundary) {
  const TriangleMesh g = test::grid(3, 3);
  const SurfaceMesh m(g);
  for (Vertex v : m.vertices()) {
    std::vector<Halfedge> out;
    m.for_each_outgoing(v, [&](Halfedge h) { out.push_back(h); });
    if (m.is_boundary(v)) {
      EXPECT_TRUE(m.is_boundary(out.back()));
      for (std::size_t i = 0; i + 1 < out.size(); ++i) EXPECT_FALSE(m.is_boundary(out[i]));
    }
    // Consecutive outgoing edges turn left (positive cross product) around v.
    const Vec3& p = g.positions[v.idx];
    for (std::size_t i = 0; i + 1 < out.size(); ++i) {
      const Vec3 a = g.positions[m.tip(out[i]).idx] - p, b = g.positions[m.tip(out[i + 1]).idx] - p;
      EXPECT_GT(a.x() * b.y() - a.y() * b.x(), 0) << "vertex " << v.idx;
    }
  }
}

TEST(SurfaceMesh, TorusHasGenusOne) {
  const TriangleMesh t = test::torus(8, 5);
  const SurfaceMesh m(t);
  expect_consistent(m, t.triangles);
  EXPECT_EQ(m.euler_characteristic(), 0);
  EXPECT_EQ(m.num_boundary_loops(), 0);
  EXPECT_EQ(m.component_topology()[0].genus, 1);
}

TEST(SurfaceMesh, ComponentsAndUnreferencedVertices) {
  TriangleMesh two = test::tetrahedron();
  const TriangleMesh g = test::grid(2, 2);
  const int offset = two.num_vertices() + 1;  // vertex 4 stays unreferenced
  two.positions.emplace_back(9, 9, 9);
  for (const Vec3& p : g.positions) two.positions.push_back(p);
  for (Triangle t : g.triangles)
    two.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  const SurfaceMesh m(two);
  expect_consistent(m, two.triangles);
  int count = 0;
  const VertexData<int> comp = m.vertex_components(&count);
  EXPECT_EQ(count, 2);
  EXPECT_EQ(comp[Vertex(0)], 0);
  EXPECT_EQ(comp[Vertex(4)], -1);
  EXPECT_TRUE(m.is_isolated(Vertex(4)));
  EXPECT_EQ(comp[Vertex(offset)], 1);
  const auto topo = m.component_topology();
  EXPECT_EQ(topo[0].euler, 2);
  EXPECT_EQ(topo[1].euler, 1);
  EXPECT_EQ(topo[1].boundaries, 1);
  EXPECT_EQ(m.euler_characteristic(), 3);
}

TEST(SurfaceMesh, RefusesNonManifoldEdgeNamingIt) {
  // Three triangles on edge (0,1).
  const std::vector<Triangle> faces = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  try {
    SurfaceMesh m(5, faces);
    FAIL() << "accepted a non-manifold edge";
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("non-manifold edges"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(0,1)"), std::string::npos) << e.what();
  }
}

TEST(SurfaceMesh, RefusesInconsistentOrientation) {
  const std::vector<Triangle> faces = {{0, 1, 2}, {0, 1, 3}};
  EXPECT_THROW(SurfaceMesh(4, faces), TopologyError);
}

TEST(SurfaceMesh, RefusesBowtieAndDoubleCone) {
  // Two triangles sharing only vertex 0: a pinched boundary vertex.
  const std::vector<Triangle> bowtie = {{0, 1, 2}, {0, 3, 4}};
  try {
    SurfaceMesh m(5, bowtie);
    FAIL() << "accepted a bowtie";
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("vertices 0"), std::string::npos) << e.what();
  }
  // Two closed tetrahedra glued at vertex 0: interior non-manifold vertex, no boundary.
  std::vector<Triangle> cones = test::tetrahedron().triangles;
  for (Triangle t : test::tetrahedron().triangles) {
    for (int& v : t) v = v == 0 ? 0 : v + 3;
    cones.push_back(t);
  }
  EXPECT_THROW(SurfaceMesh(7, cones), TopologyError);
}

TEST(SurfaceMesh, RefusesBadIndices) {
  const std::vector<Triangle> out_of_range = {{0, 1, 5}};
  EXPECT_THROW(SurfaceMesh(3, out_of_range), TopologyError);
  const std::vector<Triangle> repeated = {{0, 1, 1}};
  EXPECT_THROW(SurfaceMesh(3, repeated), TopologyError);
}

TEST(MeshData, TypedPerElementStorage) {
  const SurfaceMesh m(test::tetrahedron());
  EdgeData<double> length(static_cast<std::size_t>(m.num_edges()), 0.0);
  for (Edge e : m.edges()) length[e] = e.idx;
  EXPECT_EQ(length.size(), 6u);
  EXPECT_EQ(length[Edge(5)], 5.0);
  EXPECT_EQ(length.raw().size(), 6u);
}

}  // namespace
}  // namespace ricci

namespace ricci {
namespace {

TEST(SurfaceMesh, FlipRewiresTwoFacesAndKeepsInvariants) {
  // Unit square split along (0,2); flipping makes it split along (1,3).
  const std::vector<Triangle> faces = {{0, 1, 2}, {0, 2, 3}};
  SurfaceMesh m(4, faces);
  Edge diagonal;
  for (Edge e : m.edges())
    if (!m.is_boundary(e)) diagonal = e;
  ASSERT_TRUE(diagonal.valid());
  ASSERT_TRUE(m.flip(diagonal));
  const Halfedge h = SurfaceMesh::halfedge(diagonal);
  std::set<int> ends = {m.tail(h).idx, m.tip(h).idx};
  EXPECT_EQ(ends, (std::set<int>{1, 3}));
  for (Halfedge x : m.halfedges()) {
    EXPECT_EQ(m.prev(m.next(x)), x);
    EXPECT_EQ(m.tip(x), m.tail(m.next(x)));
    if (!m.is_boundary(x)) {
      EXPECT_EQ(m.halfedge(m.corner(x)), x);
    }
  }
  for (Vertex v : m.vertices()) EXPECT_EQ(m.degree(v), v.idx % 2 == 1 ? 3 : 2);
  EXPECT_EQ(m.num_boundary_loops(), 1);
  // Flipping back restores the original diagonal; boundary edges refuse.
  ASSERT_TRUE(m.flip(diagonal));
  ends = {m.tail(h).idx, m.tip(h).idx};
  EXPECT_EQ(ends, (std::set<int>{0, 2}));
  for (Edge e : m.edges()) {
    if (m.is_boundary(e)) {
      EXPECT_FALSE(m.flip(e));
    }
  }
}

TEST(SurfaceMesh, ManyRandomFlipsOnATorusKeepEulerCharacteristic) {
  SurfaceMesh m(test::torus(7, 6));
  unsigned state = 12345;
  for (int k = 0; k < 500; ++k) {
    state = state * 1103515245u + 12345u;
    m.flip(Edge(static_cast<int>(state % static_cast<unsigned>(m.num_edges()))));
  }
  int corners = 0;
  for (Vertex v : m.vertices()) corners += m.degree(v);
  EXPECT_EQ(corners, 2 * m.num_edges());
  for (Halfedge x : m.halfedges()) {
    ASSERT_EQ(m.prev(m.next(x)), x);
    ASSERT_EQ(m.next(m.next(m.next(x))), x);
    ASSERT_EQ(m.tip(x), m.tail(m.next(x)));
  }
  EXPECT_EQ(m.euler_characteristic(), 0);
}

// Handle for handle: every navigation query of a against b.
using test::expect_same_handles;

// as_constructed: true as constructed, copied, or cut by without_faces from such a mesh; false
// after a flip, and for a cut of a flipped mesh. Where true, the construction from triangles()
// gives the mesh back handle for handle.
TEST(SurfaceMesh, AsConstructedUntilAFlip) {
  const TriangleMesh t = test::torus(7, 6);
  SurfaceMesh m(t);
  EXPECT_TRUE(m.as_constructed());
  EXPECT_TRUE(SurfaceMesh().as_constructed());
  std::vector<char> removed(static_cast<std::size_t>(m.num_faces()), 0);
  m.for_each_outgoing(Vertex(5), [&](Halfedge h) { removed[m.face(h).idx] = 1; });
  const SurfaceMesh cut = m.without_faces(removed);
  EXPECT_TRUE(cut.as_constructed());
  expect_same_handles(SurfaceMesh(cut.num_vertices(), cut.triangles()), cut);
  const SurfaceMesh copy = m;
  EXPECT_TRUE(copy.as_constructed());
  expect_same_handles(SurfaceMesh(m.num_vertices(), m.triangles()), m);
  SurfaceMesh flipped = m;
  bool any = false;
  for (Edge e : flipped.edges())
    if (flipped.flip(e)) {
      any = true;
      break;
    }
  ASSERT_TRUE(any);
  EXPECT_FALSE(flipped.as_constructed());
  EXPECT_FALSE(flipped.without_faces(removed).as_constructed());
  EXPECT_TRUE(m.as_constructed());  // the copy flipped, not m
}

// without_faces against the construction from the kept faces: a star (the punctured disk and
// sphere maps), random subsets (whichever of the two refuses, both must), nothing and everything.
TEST(SurfaceMesh, WithoutFacesIsTheConstructionFromTheKeptFaces) {
  std::vector<TriangleMesh> meshes = {test::grid(6, 5), test::torus(7, 6), test::tetrahedron(),
                                      test::square_with_two_holes()};
  unsigned state = 2024;
  auto random = [&state] {
    state = state * 1103515245u + 12345u;
    return state >> 8;
  };
  int compared = 0, refused = 0;
  for (const TriangleMesh& input : meshes) {
    const SurfaceMesh m(input);
    auto check = [&](const std::vector<char>& removed) {
      std::vector<Triangle> kept;
      for (Face f : m.faces())
        if (!removed[f.idx]) kept.push_back(input.triangles[f.idx]);
      std::optional<SurfaceMesh> built;
      try {
        built.emplace(m.num_vertices(), kept);
      } catch (const TopologyError&) {
      }
      if (!built) {
        EXPECT_THROW(m.without_faces(removed), TopologyError);
        ++refused;
        return;
      }
      const SurfaceMesh cut = m.without_faces(removed);
      expect_same_handles(cut, *built);
      expect_consistent(cut, kept);
      EXPECT_EQ(cut.num_boundary_loops(), built->num_boundary_loops());
      ++compared;
    };
    for (Vertex v : m.vertices()) {
      std::vector<char> star(static_cast<std::size_t>(m.num_faces()), 0);
      m.for_each_outgoing(v, [&](Halfedge h) {
        if (!m.is_boundary(h)) star[m.face(h).idx] = 1;
      });
      check(star);
    }
    for (int trial = 0; trial < 200; ++trial) {
      std::vector<char> removed(static_cast<std::size_t>(m.num_faces()), 0);
      const unsigned share = 1 + random() % 4;  // 1/2 .. 1/5 of the faces
      for (char& r : removed) r = random() % (share + 1) == 0;
      check(removed);
    }
    check(std::vector<char>(static_cast<std::size_t>(m.num_faces()), 0));
    check(std::vector<char>(static_cast<std::size_t>(m.num_faces()), 1));
    EXPECT_THROW(m.without_faces(std::vector<char>(3, 0)), InvalidInput);
  }
  EXPECT_GT(compared, 300);
  EXPECT_GT(refused, 50);  // pinches happen and are refused
}

}  // namespace
}  // namespace ricci

#include "ricci/mesh/subdivide.hpp"

namespace ricci {
namespace {

TEST(Subdivide, QuadruplesFacesAndKeepsTopologyAndArea) {
  const TriangleMesh t = test::torus(6, 5);
  const TriangleMesh s = subdivide_midpoint(t, 2);
  EXPECT_EQ(s.num_faces(), 16 * t.num_faces());
  const SurfaceMesh a(t), b(s);
  EXPECT_EQ(b.euler_characteristic(), a.euler_characteristic());
  // V1 = V + E and E1 = 2E + 3F, so V2 = V1 + E1 = V + 3E + 3F.
  EXPECT_EQ(b.num_vertices(), a.num_vertices() + 3 * a.num_edges() + 3 * a.num_faces());
  auto area = [](const TriangleMesh& m) {
    double sum = 0;
    for (const Triangle& f : m.triangles)
      sum += (m.positions[f[1]] - m.positions[f[0]])
                 .cross(m.positions[f[2]] - m.positions[f[0]])
                 .norm();
    return sum / 2;
  };
  EXPECT_NEAR(area(s), area(t), 1e-12 * area(t));
  const SurfaceMesh disk(subdivide_midpoint(test::grid(3, 2), 1));
  EXPECT_EQ(disk.num_boundary_loops(), 1);
  EXPECT_EQ(disk.boundary_loops()[0].vertices.size(), 20u);
}

}  // namespace
}  // namespace ricci
