// Canonical systems of loops built handle by handle (topology/canonical_system.hpp) on the
// hyperbolic midpoint subdivision (geometry/hyperbolic_subdivision.hpp): closed forms of the
// midline, areas and angles kept by the subdivision, canonical boundary words, unimodular
// intersection matrices, and holonomies that agree between the subdivided mesh and the walk
// across the input's faces.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "../src/layout/developer.hpp"
#include "fixtures.hpp"
#include "ricci/error.hpp"
#include "ricci/flow/polish_metric.hpp"
#include "ricci/geometry/hyperbolic_subdivision.hpp"
#include "ricci/layout/hyperbolic_layout.hpp"
#include "ricci/topology/canonical_system.hpp"
#include "ricci/topology/fundamental_domain.hpp"
#include "ricci/topology/surface_word.hpp"
#include "test_paths.hpp"
#include "uniformized.hpp"

namespace ricci {
namespace {

constexpr double pi = std::numbers::pi;

// The interior angle opposite x in a hyperbolic triangle with sides x, y, z.
double angle(double x, double y, double z) {
  return std::acos((std::cosh(y) * std::cosh(z) - std::cosh(x)) / (std::sinh(y) * std::sinh(z)));
}

TEST(HyperbolicSubdivision, MidlineClosedForms) {
  // Euclidean limit: the midline is half the third side.
  const double e = 1e-4;
  EXPECT_NEAR(hyperbolic_midline(5 * e, 3 * e, 4 * e) / (2.5 * e), 1, 1e-7);
  // Law of cosines at the corner: cosh d = cosh(b/2) cosh(c/2) - sinh(b/2) sinh(c/2) cos A.
  for (const auto& [a, b, c] : {std::array{2.0, 2.0, 2.0}, {1.0, 3.0, 2.5}, {0.3, 5.0, 4.9}}) {
    const double A = angle(a, b, c);
    const double d = std::acosh(std::cosh(b / 2) * std::cosh(c / 2) -
                                std::sinh(b / 2) * std::sinh(c / 2) * std::cos(A));
    EXPECT_NEAR(hyperbolic_midline(a, b, c), d, 1e-12 * (1 + d)) << a << " " << b << " " << c;
  }
}

TEST(HyperbolicSubdivision, KeepsAreasAndCornerAngles) {
  const auto& u = test::uniformized_double_torus();
  ASSERT_EQ(u.flow.status, FlowStatus::converged);
  const SurfaceMesh& m = u.flow.triangulation;
  const SurfaceMesh fine = subdivide_intrinsic(m);
  EXPECT_EQ(fine.num_faces(), 4 * m.num_faces());
  EXPECT_EQ(fine.num_vertices(), m.num_vertices() + m.num_edges());
  const EdgeData<double> fl = subdivide_hyperbolic_lengths(m, u.flow.lengths, fine);
  auto sides = [](const SurfaceMesh& mesh, const EdgeData<double>& l, Face f) {
    const Halfedge h0 = mesh.halfedge(f), h1 = mesh.next(h0), h2 = mesh.next(h1);
    return std::array{l[SurfaceMesh::edge(h0)], l[SurfaceMesh::edge(h1)], l[SurfaceMesh::edge(h2)]};
  };
  auto area = [](const std::array<double, 3>& s) {  // pi - angle sum (Gauss-Bonnet)
    return pi - angle(s[0], s[1], s[2]) - angle(s[1], s[2], s[0]) - angle(s[2], s[0], s[1]);
  };
  double worst_area = 0, worst_angle = 0;
  for (Face f : m.faces()) {
    const auto s = sides(m, u.flow.lengths, f);
    double children = 0;
    for (int c = 0; c < 4; ++c) children += area(sides(fine, fl, Face(4 * f.idx + c)));
    worst_area = std::max(worst_area, std::abs(children - area(s)));
    // The corner children keep the corners: child 0 = (a, m0, m2) the angle at a (opposite
    // side 1 of each), child 1 = (m0, b, m1) at b (opposite its side 2, the coarse side 2),
    // child 2 = (m2, m1, c) at c (opposite its side 0, the coarse side 0).
    const auto c0 = sides(fine, fl, Face(4 * f.idx));
    const auto c1 = sides(fine, fl, Face(4 * f.idx + 1));
    const auto c2 = sides(fine, fl, Face(4 * f.idx + 2));
    worst_angle = std::max({worst_angle,
                            std::abs(angle(c0[1], c0[0], c0[2]) - angle(s[1], s[0], s[2])),
                            std::abs(angle(c1[2], c1[0], c1[1]) - angle(s[2], s[0], s[1])),
                            std::abs(angle(c2[0], c2[1], c2[2]) - angle(s[0], s[1], s[2]))});
  }
  EXPECT_LT(worst_area, 1e-10);  // pi minus three arccosines: cancellation
  EXPECT_LT(worst_angle, 1e-11);
}

// Each loop meets exactly the loops it should: the intersection matrix of a basis of H1 is
// unimodular (determinant 1), and for a canonical system each loop meets one other, once.
Eigen::MatrixXd intersections(const SurfaceMesh& m, const HomologyBasis& b) {
  const auto n = static_cast<Eigen::Index>(b.loops.size());
  Eigen::MatrixXd I(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      I(i, j) = intersection_number(m, b.loops[static_cast<std::size_t>(i)],
                                    b.loops[static_cast<std::size_t>(j)]);
  return I;
}

void expect_canonical_system(const SurfaceMesh& input, const CanonicalSystem& cs, int genus) {
  ASSERT_TRUE(cs.ok()) << cs.failure;
  const SurfaceMesh& m = cs.mesh(input);
  ASSERT_EQ(cs.basis.loops.size(), static_cast<std::size_t>(2 * genus));
  for (const auto& loop : cs.basis.loops) {
    EXPECT_EQ(m.tail(loop.front()), cs.basis.root);
    EXPECT_EQ(m.tip(loop.back()), cs.basis.root);
  }
  const Word w = boundary_word(m, cs.basis);
  ASSERT_EQ(w.size(), static_cast<std::size_t>(4 * genus));
  const Eigen::MatrixXd I = intersections(m, cs.basis);
  EXPECT_TRUE(I.isApprox(-I.transpose()));
  EXPECT_NEAR(I.determinant(), 1, 1e-9);
}

TEST(CanonicalSystem, DoubleTorusHasCanonicalWordAndHolonomies) {
  const auto& u = test::uniformized_double_torus();
  const SurfaceMesh& m = u.flow.triangulation;
  const CanonicalSystem cs = canonical_system(m, u.flow.lengths, Vertex(0));
  expect_canonical_system(m, cs, 2);
  EXPECT_TRUE(cs.refined.empty());
  // The word is a product of two commutators as it is: single-letter canonical words.
  const WordSize length = [](const Word& w) { return static_cast<double>(w.size()); };
  const CanonicalBasis c = canonical_basis_in_place(boundary_word(m, cs.basis), length);
  for (std::size_t i = 0; i < c.a.size(); ++i) {
    EXPECT_EQ(c.a[i].size(), 1u);
    EXPECT_EQ(c.b[i].size(), 1u);
  }
  // Each loop meets one other, once: a_i . b_i = +-1, all else 0.
  const Eigen::MatrixXd I = intersections(m, cs.basis);
  for (Eigen::Index i = 0; i < I.rows(); ++i) EXPECT_EQ(I.row(i).cwiseAbs().sum(), 1);
  // The walks across the faces give the loops' own holonomies, and the relation holds.
  const PolishedMetric pm = polish_hyperbolic_metric(
      m, u.flow.structure, u.flow.u, VertexData<double>(static_cast<std::size_t>(m.num_vertices()), 0.0));
  const layout_detail::Developer<long double, long double> dev{m, pm.lengths};
  std::vector<MobiusL> x;
  for (std::size_t i = 0; i < cs.basis.loops.size(); ++i) {
    const MobiusL g = holonomy(m, pm.lengths, cs.basis.root, cs.basis.loops[i]);
    const auto q = dev.develop_crossings(m.halfedge(cs.basis.root), cs.crossings[i]);
    const MobiusL d = (MobiusL() << q.a, q.b, q.c, q.d).finished();
    // Equal in PSL(2, R): a walk may turn once around a face where the loop runs along its
    // sides, which flips the SU(1,1) sign.
    EXPECT_LT(static_cast<double>(std::min((g - d).cwiseAbs().maxCoeff(), (g + d).cwiseAbs().maxCoeff())), 1e-14);
    x.push_back(g);
  }
  MobiusL P = MobiusL::Identity();
  for (int l : boundary_word(m, cs.basis)) {
    const MobiusL& g = x[static_cast<std::size_t>(std::abs(l) - 1)];
    P = P * (l > 0 ? g : inverse_det1(g));
  }
  EXPECT_LT(static_cast<double>(std::min((P - MobiusL::Identity()).cwiseAbs().maxCoeff(),
                                         (P + MobiusL::Identity()).cwiseAbs().maxCoeff())),
            1e-12);
}

// On the subdivided mesh (forced here), the loops' holonomies from the subdivided lengths equal
// those of their walks across the input's faces.
TEST(CanonicalSystem, SubdividedLoopsKeepTheirHolonomies) {
  const auto& u = test::uniformized_double_torus();
  const SurfaceMesh& m = u.flow.triangulation;
  CanonicalSystemOptions options;
  options.min_refinements = 2;
  const CanonicalSystem cs = canonical_system(m, u.flow.lengths, Vertex(0), options);
  expect_canonical_system(m, cs, 2);
  ASSERT_EQ(cs.refined.size(), 2u);
  const PolishedMetric pm = polish_hyperbolic_metric(
      m, u.flow.structure, u.flow.u, VertexData<double>(static_cast<std::size_t>(m.num_vertices()), 0.0));
  EdgeData<long double> fine = subdivide_hyperbolic_lengths(m, pm.lengths, cs.refined[0]);
  fine = subdivide_hyperbolic_lengths(cs.refined[0], fine, cs.refined[1]);
  const layout_detail::Developer<long double, long double> dev{m, pm.lengths};
  for (std::size_t i = 0; i < cs.basis.loops.size(); ++i) {
    // The two frames put the root at 0 but may turn differently about it (the fine mesh's
    // halfedge at the root need not lie along the input's): a rotation conjugates, which keeps
    // p = g(0, 0) (up to the SU(1,1) sign) and |q| = |g(0, 1)|.
    const MobiusL g = holonomy(cs.refined[1], fine, cs.basis.root, cs.basis.loops[i]);
    const auto q = dev.develop_crossings(m.halfedge(cs.basis.root), cs.crossings[i]);
    EXPECT_LT(static_cast<double>(std::min(std::abs(g(0, 0) - q.a), std::abs(g(0, 0) + q.a))), 1e-12)
        << "loop " << i;
    EXPECT_NEAR(static_cast<double>(std::abs(g(0, 1))), static_cast<double>(std::abs(q.b)), 1e-12);
    EXPECT_GT(std::abs(static_cast<double>(g.trace().real())), 2);
  }
}

TEST(CanonicalSystem, TorusAndRefusals) {
  const TriangleMesh t = test::torus(24, 12);
  const SurfaceMesh m(t);
  EdgeData<double> ones(static_cast<std::size_t>(m.num_edges()), 0.1);
  const CanonicalSystem cs = canonical_system(m, ones, Vertex(0));
  expect_canonical_system(m, cs, 1);
  const Eigen::MatrixXd I = intersections(m, cs.basis);
  EXPECT_EQ(std::abs(I(0, 1)), 1);
  EXPECT_THROW(canonical_system(m, EdgeData<double>(3, 1.0), Vertex(0)), InvalidInput);
  EXPECT_THROW(canonical_system(m, ones, Vertex(m.num_vertices())), InvalidInput);
  const TriangleMesh s = test::tetrahedron();
  const SurfaceMesh sm(s);
  EXPECT_THROW(canonical_system(sm, EdgeData<double>(static_cast<std::size_t>(sm.num_edges()), 1.0),
                                Vertex(0)),
               TopologyError);
}

TEST(CanonicalSystemShared, HigherGenusMeshes) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  for (const auto& [file, genus] : {std::pair{"3holes.off", 3}, {"fertility.off", 4}}) {
    SCOPED_TRACE(file);
    const test::Uniformized u = test::hyperbolic_uniformization(read_mesh(dir / file).mesh, true);
    const FlowResult& flow = u.flow;
    ASSERT_EQ(flow.status, FlowStatus::converged);
    const SurfaceMesh& tri = flow.triangulation;
    const CanonicalSystem cs = canonical_system(tri, flow.lengths, Vertex(0));
    expect_canonical_system(tri, cs, genus);
    // The walks' holonomies satisfy the system's relation (long double), and its in-place
    // normal form stays short (handles apart, or nested a level deep).
    const PolishedMetric pm = polish_hyperbolic_metric(
        tri, flow.structure, flow.u, VertexData<double>(static_cast<std::size_t>(tri.num_vertices()), 0.0));
    const layout_detail::Developer<long double, long double> dev{tri, pm.lengths};
    std::vector<MobiusL> x;
    for (const auto& walk : cs.crossings) {
      const auto q = dev.develop_crossings(tri.halfedge(cs.basis.root), walk);
      x.push_back((MobiusL() << q.a, q.b, q.c, q.d).finished());
    }
    const Word w = boundary_word(cs.mesh(tri), cs.basis);
    MobiusL P = MobiusL::Identity();
    for (int l : w) {
      const MobiusL& g = x[static_cast<std::size_t>(std::abs(l) - 1)];
      P = P * (l > 0 ? g : inverse_det1(g));
    }
    EXPECT_LT(static_cast<double>(std::min((P - MobiusL::Identity()).cwiseAbs().maxCoeff(),
                                           (P + MobiusL::Identity()).cwiseAbs().maxCoeff())),
              1e-9);
    const WordSize length = [](const Word& v) { return static_cast<double>(v.size()); };
    const CanonicalBasis c = canonical_basis_in_place(w, length);
    for (std::size_t i = 0; i < c.a.size(); ++i) {
      EXPECT_LE(c.a[i].size(), 9u);
      EXPECT_LE(c.b[i].size(), 9u);
    }
  }
}

}  // namespace
}  // namespace ricci
