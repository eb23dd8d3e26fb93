// Fundamental domains and intersection numbers (topology/fundamental_domain.hpp): slicing along a
// homology cut graph leaves a disk whose boundary sides pair up, and the canonical basis of the
// surface word has the intersection matrix of a symplectic basis.
#include <gtest/gtest.h>

#include "fixtures.hpp"
#include "ricci/error.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/topology/fundamental_domain.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

struct Surface {
  TriangleMesh t;
  SurfaceMesh mesh;
  HomologyBasis basis;
};

Surface load(const TriangleMesh& t) {
  Surface s{t, SurfaceMesh(t), {}};
  s.basis = homology_basis(s.mesh, edge_lengths(s.mesh, t.positions));
  return s;
}

void expect_disk_with_paired_sides(const SurfaceMesh& mesh, const HomologyBasis& b) {
  const FundamentalDomain d = slice_along(mesh, b.cut);
  ASSERT_EQ(d.disk.num_faces(), mesh.num_faces());
  EXPECT_EQ(d.disk.num_boundary_loops(), 1);
  EXPECT_EQ(d.disk.euler_characteristic(), 1);
  int cut_edges = 0;
  for (Edge e : mesh.edges()) cut_edges += b.cut[e];
  ASSERT_EQ(static_cast<int>(d.boundary.size()), 2 * cut_edges);
  for (std::size_t k = 0; k < d.boundary.size(); ++k) {
    const int p = d.partner[k];
    ASSERT_GE(p, 0);
    ASSERT_NE(p, static_cast<int>(k));
    EXPECT_EQ(d.partner[static_cast<std::size_t>(p)], static_cast<int>(k));
    EXPECT_EQ(d.original_edge[k], d.original_edge[static_cast<std::size_t>(p)]);
    EXPECT_TRUE(b.cut[d.original_edge[k]]);
    // The two sides of a cut edge run in opposite directions on the surface.
    const Halfedge h = d.boundary[k], g = d.boundary[static_cast<std::size_t>(p)];
    auto orig = [&](Vertex v) { return d.original_vertex[static_cast<std::size_t>(v.idx)]; };
    EXPECT_EQ(orig(d.disk.tail(h)), orig(d.disk.tip(g)));
    EXPECT_EQ(orig(d.disk.tip(h)), orig(d.disk.tail(g)));
    // Consecutive boundary halfedges chain.
    EXPECT_EQ(d.disk.tip(h), d.disk.tail(d.boundary[(k + 1) % d.boundary.size()]));
  }
  // The faces keep their vertices, through the copies.
  for (Face f : mesh.faces()) {
    const auto a = mesh.face_vertices(f), c = d.disk.face_vertices(f);
    for (int i = 0; i < 3; ++i)
      EXPECT_EQ(d.original_vertex[static_cast<std::size_t>(c[static_cast<std::size_t>(i)].idx)],
                a[static_cast<std::size_t>(i)].idx);
  }
}

TEST(FundamentalDomain, TorusSlicesIntoADiskWithPairedSides) {
  const Surface s = load(test::torus(24, 12));
  expect_disk_with_paired_sides(s.mesh, s.basis);
}

TEST(FundamentalDomain, DoubleTorusSlicesIntoADiskWithPairedSides) {
  const Surface s = load(read_mesh(test::data_dir() / "double-torus.obj").mesh);
  expect_disk_with_paired_sides(s.mesh, s.basis);
}

TEST(FundamentalDomain, EmptyCutKeepsTheSurface) {
  const Surface s = load(test::torus(8, 6));
  const FundamentalDomain d =
      slice_along(s.mesh, EdgeData<char>(static_cast<std::size_t>(s.mesh.num_edges()), 0));
  EXPECT_EQ(d.disk.num_vertices(), s.mesh.num_vertices());
  EXPECT_TRUE(d.boundary.empty());
  EXPECT_EQ(d.disk.euler_characteristic(), 0);
}

TEST(FundamentalDomain, RefusesWrongInput) {
  const Surface s = load(test::torus(8, 6));
  EXPECT_THROW(slice_along(s.mesh, EdgeData<char>(3, 0)), InvalidInput);
  const TriangleMesh g = test::grid(3, 3);
  const SurfaceMesh open(g);
  EXPECT_THROW(slice_along(open, EdgeData<char>(static_cast<std::size_t>(open.num_edges()), 0)),
               TopologyError);
  EXPECT_THROW(intersection_number(s.mesh, {}, s.basis.loops[0]), InvalidInput);
  EXPECT_THROW(intersection_number(s.mesh, {s.basis.loops[0].front()}, s.basis.loops[0]),
               InvalidInput);
}

// The intersection matrix of closed paths: antisymmetric, and a face loop meets nothing.
TEST(Intersection, TorusLoopsMeetOnceAndFacesNever) {
  const Surface s = load(test::torus(24, 12));
  const auto& x = s.basis.loops;
  ASSERT_EQ(x.size(), 2u);
  EXPECT_EQ(intersection_number(s.mesh, x[0], x[0]), 0);
  EXPECT_EQ(intersection_number(s.mesh, x[1], x[1]), 0);
  const int i01 = intersection_number(s.mesh, x[0], x[1]);
  EXPECT_EQ(std::abs(i01), 1);
  EXPECT_EQ(intersection_number(s.mesh, x[1], x[0]), -i01);
  // A loop going around a face through the root is null-homologous.
  const Halfedge h = s.mesh.halfedge(s.basis.root);
  const std::vector<Halfedge> around = {h, s.mesh.next(h), s.mesh.next(s.mesh.next(h))};
  for (const auto& loop : x) {
    EXPECT_EQ(intersection_number(s.mesh, around, loop), 0);
    EXPECT_EQ(intersection_number(s.mesh, loop, around), 0);
    // Adding the face loop changes the path but not its homology class.
    std::vector<Halfedge> longer = around;
    longer.insert(longer.end(), loop.begin(), loop.end());
    EXPECT_EQ(intersection_number(s.mesh, longer, x[0] == loop ? x[1] : x[0]),
              intersection_number(s.mesh, loop, x[0] == loop ? x[1] : x[0]));
  }
}

// In the plane's orientation the x axis meets the y axis with +1: on a flat square torus (grid
// with opposite sides glued), the loop along +x meets the loop along +y once, positively.
TEST(Intersection, SignConventionOnTheFlatTorus) {
  const int n = 6;
  std::vector<Triangle> faces;
  auto id = [&](int i, int j) { return ((i % n + n) % n) + n * ((j % n + n) % n); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  const SurfaceMesh mesh(n * n, faces);
  auto halfedge = [&](int a, int b) {
    Halfedge found;
    mesh.for_each_outgoing(Vertex(a), [&](Halfedge h) {
      if (mesh.tip(h).idx == b) found = h;
    });
    return found;
  };
  std::vector<Halfedge> along_x, along_y;
  for (int i = 0; i < n; ++i) along_x.push_back(halfedge(id(i, 2), id(i + 1, 2)));
  for (int j = 0; j < n; ++j) along_y.push_back(halfedge(id(3, j), id(3, j + 1)));
  EXPECT_EQ(intersection_number(mesh, along_x, along_y), 1);
  EXPECT_EQ(intersection_number(mesh, along_y, along_x), -1);
}

// The canonical a_i, b_i of the surface word, as paths on the mesh, form a symplectic basis:
// a_i . b_j = delta_ij, a_i . a_j = b_i . b_j = 0 (this holds for the relation
// [a_1, b_1] ... [a_g, b_g] read with the fundamental domain on the left).
void expect_symplectic(const Surface& s, int genus) {
  const Word relation = boundary_word(s.mesh, s.basis);
  const CanonicalBasis c = canonical_basis(relation);
  ASSERT_EQ(static_cast<int>(c.a.size()), genus);
  std::vector<std::vector<Halfedge>> a, b;
  for (int i = 0; i < genus; ++i) {
    a.push_back(word_path(s.basis, c.a[static_cast<std::size_t>(i)]));
    b.push_back(word_path(s.basis, c.b[static_cast<std::size_t>(i)]));
  }
  for (int i = 0; i < genus; ++i)
    for (int j = 0; j < genus; ++j) {
      const auto ui = static_cast<std::size_t>(i), uj = static_cast<std::size_t>(j);
      EXPECT_EQ(intersection_number(s.mesh, a[ui], b[uj]), i == j ? 1 : 0) << i << " " << j;
      EXPECT_EQ(intersection_number(s.mesh, b[uj], a[ui]), i == j ? -1 : 0) << i << " " << j;
      EXPECT_EQ(intersection_number(s.mesh, a[ui], a[uj]), 0) << i << " " << j;
      EXPECT_EQ(intersection_number(s.mesh, b[ui], b[uj]), 0) << i << " " << j;
    }
}

TEST(Intersection, CanonicalBasisOfTheTorusIsSymplectic) { expect_symplectic(load(test::torus(24, 12)), 1); }

TEST(Intersection, CanonicalBasisOfTheDoubleTorusIsSymplectic) {
  expect_symplectic(load(read_mesh(test::data_dir() / "double-torus.obj").mesh), 2);
}

TEST(Intersection, CanonicalBasesOfSharedClosedSurfacesAreSymplectic) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  for (const auto& [name, genus] :
       std::vector<std::pair<std::string, int>>{{"3holes.off", 3}, {"fertility.off", 4}, {"botijo.off", 5}}) {
    SCOPED_TRACE(name);
    expect_symplectic(load(read_mesh(dir / name).mesh), genus);
  }
}

}  // namespace
}  // namespace ricci
