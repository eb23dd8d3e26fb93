// The discrete Dirichlet domain of a closed hyperbolic surface (layout/dirichlet_domain.hpp),
// faces placed in it along tracked edges, and the harmonic unfolding of a folded drawing
// (layout/harmonic_untangle.hpp), on the double torus uniformized without flips.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "fixtures.hpp"
#include "ricci/error.hpp"
#include "ricci/flow/ricci_flow.hpp"
#include "ricci/flow/targets.hpp"
#include "ricci/geometry/edge_lengths.hpp"
#include "ricci/geometry/triangle.hpp"
#include "ricci/layout/dirichlet_domain.hpp"
#include "ricci/layout/harmonic_untangle.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/topology/flip_tracking.hpp"
#include "ricci/topology/homology.hpp"
#include "ricci/topology/shortest_paths.hpp"
#include "test_paths.hpp"
#include "uniformized.hpp"

namespace ricci {
namespace {

using Complex = std::complex<double>;
constexpr double pi = std::numbers::pi;

struct Uniformized {
  const SurfaceMesh& mesh;
  const EdgeData<double>& lengths;
};

Uniformized double_torus() {
  const test::Uniformized& u = test::uniformized_double_torus();
  EXPECT_EQ(u.flow.status, FlowStatus::converged) << u.flow.message;
  return {u.mesh, u.flow.lengths};
}

// Every placed face has the metric's side lengths (hyperbolic distances between its corners).
void expect_input_triangles(const Uniformized& u, const DomainPlacement& p) {
  for (Face f : u.mesh.faces()) {
    const Halfedge h0 = u.mesh.halfedge(f);
    for (Halfedge h : {h0, u.mesh.next(h0), u.mesh.next(u.mesh.next(h0))}) {
      const Vec2 a = p.corner_uv[static_cast<std::size_t>(u.mesh.corner(h).idx)];
      const Vec2 b = p.corner_uv[static_cast<std::size_t>(u.mesh.corner(u.mesh.next(h)).idx)];
      EXPECT_NEAR(hyperbolic_distance({a.x(), a.y()}, {b.x(), b.y()}),
                  u.lengths[SurfaceMesh::edge(h)], 1e-9);
    }
  }
}

// The double torus's own faces placed in its Dirichlet domain along their (trivial) paths.
DomainPlacement placed_in_own_domain(const Uniformized& u) {
  const DirichletDomain d = dirichlet_domain(u.mesh, u.lengths, Vertex(0));
  const auto paths = track_edges(u.mesh, {});
  if (!paths) throw std::runtime_error("no paths");
  return place_tracked(d, u.mesh, u.lengths, u.mesh, *paths);
}

Complex corner(const DirichletDomain& d, int c) {
  const Vec2& p = d.layout.corner[Corner(c)];
  return {p.x(), p.y()};
}

// The homology basis's shortest-path tree from the same root, given to the domain, gives the
// same domain to the bit (one Dijkstra instead of two in the hyperbolic map); a tree from another
// vertex, or of another mesh's size, is refused.
TEST(DirichletDomain, TheHomologyBasisTreeGivesTheSameDomain) {
  const Uniformized u = double_torus();
  const int root = 17;
  ShortestPaths tree;
  const HomologyBasis b = homology_basis(u.mesh, u.lengths, root, &tree);
  ASSERT_EQ(b.root.idx, root);
  const ShortestPaths own = shortest_paths(u.mesh, u.lengths, {Vertex(root)});
  EXPECT_EQ(tree.dist, own.dist);
  EXPECT_EQ(tree.via, own.via);
  const DirichletDomain plain = dirichlet_domain(u.mesh, u.lengths, Vertex(root));
  const DirichletDomain given = dirichlet_domain(u.mesh, u.lengths, Vertex(root), &tree);
  EXPECT_EQ(given.cut.raw(), plain.cut.raw());
  ASSERT_EQ(given.layout.corner.size(), plain.layout.corner.size());
  for (std::size_t c = 0; c < plain.layout.corner.size(); ++c)
    ASSERT_EQ(given.layout.corner.raw()[c], plain.layout.corner.raw()[c]) << "corner " << c;
  ASSERT_EQ(given.pairings.size(), plain.pairings.size());
  ASSERT_GE(plain.pairings.size(), 8u);
  for (std::size_t k = 0; k < plain.pairings.size(); ++k)
    EXPECT_EQ(given.pairings[k], plain.pairings[k]) << "pairing " << k;
  // The given tree is the one used: distances from another vertex (shifted to 0 at the centre)
  // grow another disk.
  ShortestPaths other = shortest_paths(u.mesh, u.lengths, {Vertex(root + 400)});
  const double shift = other.dist[static_cast<std::size_t>(root)];
  for (double& d : other.dist) d = std::abs(d - shift);
  const DirichletDomain moved = dirichlet_domain(u.mesh, u.lengths, Vertex(root), &other);
  EXPECT_NE(moved.cut.raw(), plain.cut.raw());
  EXPECT_THROW(dirichlet_domain(u.mesh, u.lengths, Vertex(root + 1), &tree), InvalidInput);
  ShortestPaths short_tree = tree;
  short_tree.dist.pop_back();
  EXPECT_THROW(dirichlet_domain(u.mesh, u.lengths, Vertex(root), &short_tree), InvalidInput);
}

// Every face sits near its lift nearest 0: no side pairing brings its centroid closer by more
// than the faces' size (the domain is discrete: its cut runs along edges, not bisectors).
TEST(DirichletDomain, FacesSitAtTheirLiftNearestTheCentre) {
  const Uniformized u = double_torus();
  const DirichletDomain d = dirichlet_domain(u.mesh, u.lengths, Vertex(0));
  EXPECT_NEAR(std::abs(corner(d, u.mesh.corner(u.mesh.halfedge(Vertex(0))).idx)), 0, 1e-15);
  double longest = 0;
  for (double l : u.lengths.raw()) longest = std::max(longest, l);
  ASSERT_GE(d.pairings.size(), 8u);  // at least the 4g sides of a genus-2 domain
  for (const Mobius& A : d.pairings) {
    EXPECT_NEAR(std::abs(A.determinant() - 1.0), 0, 1e-9);
    EXPECT_GT(std::abs(A.trace().real()), 2);  // hyperbolic: a deck transformation
  }
  int worse = 0;
  for (Face f : u.mesh.faces()) {
    const Complex c =
        (corner(d, 3 * f.idx) + corner(d, 3 * f.idx + 1) + corner(d, 3 * f.idx + 2)) / 3.0;
    for (const Mobius& A : d.pairings)
      worse += hyperbolic_distance(act(A, c), 0) < hyperbolic_distance(c, 0) - 2 * longest;
  }
  EXPECT_EQ(worse, 0);
  EXPECT_GT(d.min_gap, 1e-3);  // compact: the tree-cotree domain of this mesh reaches further
  int sides = 0;
  for (Edge e : u.mesh.edges()) sides += d.cut[e];
  EXPECT_EQ(sides, u.mesh.num_edges() - (u.mesh.num_faces() - 1));  // complement of a dual tree
}

// Placing the mesh's own faces along their (trivial) paths reproduces the layout's triangles:
// side lengths equal the metric's, no face inverted, every edge's frames mutually inverse.
TEST(DirichletDomain, TrackedPlacementOfTheSameTriangulationIsExact) {
  const Uniformized u = double_torus();
  DomainPlacement p = placed_in_own_domain(u);
  expect_input_triangles(u, p);
  const HarmonicUntangleResult r = harmonic_untangle(u.mesh, p);
  EXPECT_EQ(r.inconsistent_edges, 0);
  EXPECT_EQ(r.flipped_before, 0);
  EXPECT_EQ(r.moved_vertices, 0);  // nothing folded: nothing moves
}

// A vertex pushed across its neighbours folds its star; the harmonic map of the drawing unfolds
// it, and vertices far from it stay where the conformal drawing put them.
TEST(HarmonicUntangle, UnfoldsAPushedVertexAndLeavesTheRest) {
  const Uniformized u = double_torus();
  DomainPlacement p = placed_in_own_domain(u);
  const Vertex v(100);
  // Push v beyond a neighbour: to twice that neighbour's position in v's frame.
  const Halfedge out = u.mesh.halfedge(v);
  const Complex w = act(p.edge_frame[static_cast<std::size_t>(out.idx)], Complex(0));
  p.offset[static_cast<std::size_t>(v.idx)] = 1.8 * w / (1.0 + 0.8 * std::norm(w));
  for (Face f : u.mesh.faces()) {  // redraw
    const auto vs = u.mesh.face_vertices(f);
    for (std::size_t k = 0; k < 3; ++k) {
      const std::size_t c = 3 * static_cast<std::size_t>(f.idx) + k;
      const Complex z = act(p.corner_frame[c], p.offset[static_cast<std::size_t>(vs[k].idx)]);
      p.corner_uv[c] = Vec2(z.real(), z.imag());
    }
  }
  const std::vector<Complex> before = p.offset;
  const HarmonicUntangleResult r = harmonic_untangle(u.mesh, p);
  EXPECT_GT(r.flipped_before, 0);
  EXPECT_EQ(r.flipped_after, 0);
  EXPECT_EQ(r.inconsistent_edges, 0);
  // Far from v (beyond 4 rings) the drawing barely moves.
  std::vector<int> depth(static_cast<std::size_t>(u.mesh.num_vertices()), -1);
  std::vector<int> frontier{v.idx};
  depth[static_cast<std::size_t>(v.idx)] = 0;
  for (int k = 1; k <= 4; ++k) {
    std::vector<int> next;
    for (int x : frontier)
      u.mesh.for_each_outgoing(Vertex(x), [&](Halfedge h) {
        const auto y = static_cast<std::size_t>(u.mesh.tip(h).idx);
        if (depth[y] < 0) {
          depth[y] = k;
          next.push_back(static_cast<int>(y));
        }
      });
    frontier = std::move(next);
  }
  double far_move = 0;
  for (std::size_t x = 0; x < before.size(); ++x)
    if (depth[x] < 0) far_move = std::max(far_move, hyperbolic_distance(before[x], p.offset[x]));
  EXPECT_LT(far_move, 0.05);
}

// The straight-triangle repairs change nothing in a drawing without inverted faces (the
// double torus placed exactly); on adis16480 they take the last 35 to 0
// (HyperbolicMapShared.EveryClosedHigherGenusMesh).
TEST(HarmonicUntangle, StraightRepairsLeaveAValidDrawingAlone) {
  const Uniformized u = double_torus();
  DomainPlacement p = placed_in_own_domain(u);
  const std::vector<Vec2> before = p.corner_uv;
  EXPECT_EQ(untangle_straight(u.mesh, p), 0);
  EXPECT_EQ(unfold_straight(u.mesh, p), 0);
  for (std::size_t c = 0; c < before.size(); ++c) EXPECT_EQ(p.corner_uv[c], before[c]);
}

// Isometric flips of the hyperbolic metric (the other diagonal of each unfolded quad, by the
// cosine law) change the triangulation but not the surface: the input faces placed along their
// edges' tracked paths through the flipped triangulation must be the input triangles again.
TEST(DirichletDomain, InputFacesComeBackThroughIsometricFlips) {
  const Uniformized u = double_torus();
  EdgeData<double> lengths = u.lengths;
  SurfaceMesh cur = u.mesh;
  std::mt19937 rng(2);
  std::uniform_int_distribution<int> pick(0, u.mesh.num_edges() - 1);
  auto angle = [](double opposite, double b, double c) {
    return triangle_angles(Geometry::hyperbolic, {opposite, b, c})[0];
  };
  std::vector<int> flips;
  for (int tries = 0; flips.size() < 2000 && tries < 400000; ++tries) {
    const Edge e(pick(rng));
    const Halfedge h = SurfaceMesh::halfedge(e), t = SurfaceMesh::twin(h);
    const Halfedge a1 = cur.next(h), a2 = cur.next(a1), b1 = cur.next(t), b2 = cur.next(b1);
    const Edge side[4] = {SurfaceMesh::edge(a1), SurfaceMesh::edge(a2), SurfaceMesh::edge(b1),
                          SurfaceMesh::edge(b2)};
    bool distinct = cur.face(h) != cur.face(t);
    for (int i = 0; i < 4; ++i) {
      distinct = distinct && side[i] != e;
      for (int j = i + 1; j < 4; ++j) distinct = distinct && side[i] != side[j];
    }
    if (!distinct) continue;
    const double lij = lengths[e], ljk = lengths[side[0]], lki = lengths[side[1]],
                 lil = lengths[side[2]], llj = lengths[side[3]];
    const double at_i = angle(ljk, lij, lki) + angle(llj, lij, lil);
    const double at_j = angle(lki, lij, ljk) + angle(lil, lij, llj);
    if (!(at_i < pi - 1e-3 && at_j < pi - 1e-3)) continue;  // a convex quad
    const double lkl = std::acosh(std::cosh(lki) * std::cosh(lil) -
                                  std::sinh(lki) * std::sinh(lil) * std::cos(at_i));
    if (!is_valid_triangle(Geometry::hyperbolic, {lkl, lki, lil}) ||
        !is_valid_triangle(Geometry::hyperbolic, {lkl, ljk, llj}) || !(lkl > lij) || !cur.flip(e))
      continue;  // longer diagonals only, so the paths wander
    lengths[e] = lkl;
    flips.push_back(e.idx);
  }
  ASSERT_GT(flips.size(), 1000u);
  SurfaceMesh flipped;
  const auto paths = track_edges(u.mesh, flips, &flipped);
  ASSERT_TRUE(paths.has_value());
  std::size_t crossings = 0;
  for (const TrackedEdge& path : *paths) crossings += path.crossings.size();
  EXPECT_GT(crossings, 1000u);
  const DirichletDomain d = dirichlet_domain(flipped, lengths, Vertex(0));
  DomainPlacement p = place_tracked(d, flipped, lengths, u.mesh, *paths);
  EXPECT_EQ(p.open_faces, 0);
  for (Edge e : u.mesh.edges()) {  // each edge, developed, has its input length
    const Mobius& G = p.edge_frame[static_cast<std::size_t>(SurfaceMesh::halfedge(e).idx)];
    EXPECT_NEAR(hyperbolic_distance(0, act(G, 0)), u.lengths[e], 1e-8) << "edge " << e.idx;
  }
  int inverted = 0;
  for (Face f : u.mesh.faces()) {
    const std::size_t c = 3 * static_cast<std::size_t>(f.idx);
    const Vec2 e1 = p.corner_uv[c + 1] - p.corner_uv[c], e2 = p.corner_uv[c + 2] - p.corner_uv[c];
    inverted += !(e1.x() * e2.y() - e1.y() * e2.x() > 0);
  }
  EXPECT_EQ(inverted, 0);
}

// Nearest lifts (the fallback) are right for faces much smaller than the injectivity radius:
// the double torus's own faces come out as its triangles, uninverted.
TEST(DirichletDomain, NearestLiftsPlaceSmallFaces) {
  const Uniformized u = double_torus();
  const DirichletDomain d = dirichlet_domain(u.mesh, u.lengths, Vertex(0));
  const DomainPlacement p = place_in_domain(d, u.mesh, u.mesh);
  expect_input_triangles(u, p);
  DomainPlacement q = p;
  EXPECT_EQ(harmonic_untangle(u.mesh, q).flipped_before, 0);
}

}  // namespace
}  // namespace ricci
