// Conformal maps of closed genus-0 surfaces onto the unit sphere, and the spherical layout under
// them: an inscribed convex polyhedron is its own uniformization, exact maps keep every length
// cross ratio, the two methods agree, the Mobius normalisation is unique up to rotation, rigid
// motion and scale change nothing, and every closed genus-0 shared mesh maps with its centroid at
// the origin and no face turned inward.
#include <gtest/gtest.h>

#include <unistd.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <utility>
#include <string>

#include "fixtures.hpp"
#include "ricci/error.hpp"
#include "ricci/geometry/triangle.hpp"
#include "ricci/layout/sphere_layout.hpp"
#include "ricci/maps/sphere_map.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/subdivide.hpp"
#include "same_handles.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

// The regular icosahedron, outward, midpoint-subdivided `levels` times and projected onto the
// sphere of radius r about c.
TriangleMesh icosphere(int levels, double r = 1, const Vec3& c = Vec3::Zero()) {
  const double phi = (1 + std::sqrt(5.0)) / 2;
  TriangleMesh m;
  for (double s : {-1.0, 1.0})
    for (double t : {-1.0, 1.0}) {
      m.positions.emplace_back(s, t * phi, 0);
      m.positions.emplace_back(0, s, t * phi);
      m.positions.emplace_back(t * phi, 0, s);
    }
  // The faces: the triples of mutually adjacent vertices (edge length 2), turned outward.
  const int n = m.num_vertices();
  auto adjacent = [&](int a, int b) {
    return std::abs((m.positions[a] - m.positions[b]).norm() - 2) < 1e-9;
  };
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      for (int c2 = b + 1; c2 < n; ++c2)
        if (adjacent(a, b) && adjacent(b, c2) && adjacent(a, c2)) {
          const Vec3 &p = m.positions[a], &q = m.positions[b], &s = m.positions[c2];
          if ((q - p).cross(s - p).dot(p + q + s) > 0)
            m.triangles.push_back({a, b, c2});
          else
            m.triangles.push_back({a, c2, b});
        }
  m = subdivide_midpoint(m, levels);
  for (Vec3& p : m.positions) p = c + r * p.normalized();
  return m;
}

// Largest distance between R a_i and b_i for the rotation R fitting a to b best (Kabsch); infinity
// if the best orthogonal fit is a reflection.
double rotation_mismatch(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) H += a[i] * b[i].transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d R = svd.matrixV() * svd.matrixU().transpose();
  if (R.determinant() < 0) return std::numeric_limits<double>::infinity();
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (R * a[i] - b[i]).norm());
  return worst;
}

// A third of the input area of each face at each vertex: the weights map_to_sphere centres with.
std::vector<double> vertex_weights(const TriangleMesh& t) {
  std::vector<double> w(t.positions.size(), 0.0);
  for (const Triangle& f : t.triangles) {
    const double area = (t.positions[f[1]] - t.positions[f[0]])
                            .cross(t.positions[f[2]] - t.positions[f[0]])
                            .norm() /
                        2;
    for (int v : f) w[v] += area / 3;
  }
  return w;
}

Vec3 weighted_centroid(const std::vector<Vec3>& x, const std::vector<double>& w) {
  Vec3 c = Vec3::Zero();
  double total = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    c += w[i] * x[i];
    total += w[i];
  }
  return c / total;
}

// Largest relative difference over the edges between the length cross ratios
// l_il l_jk / (l_lj l_ki) of the two vertex sets (faces (i, j, k) and (j, i, l) at edge ij):
// zero exactly when one is a vertex scaling of the other on this triangulation.
double cross_ratio_mismatch(const SurfaceMesh& m, const std::vector<Vec3>& p,
                            const std::vector<Vec3>& q) {
  auto lcr = [&](const std::vector<Vec3>& x, Edge e) {
    const Halfedge h = SurfaceMesh::halfedge(e), t = SurfaceMesh::twin(h);
    const int i = m.tail(h).idx, j = m.tip(h).idx;
    const int k = m.tip(m.next(h)).idx, l = m.tip(m.next(t)).idx;
    return (x[i] - x[l]).norm() * (x[j] - x[k]).norm() /
           ((x[l] - x[j]).norm() * (x[k] - x[i]).norm());
  };
  double worst = 0;
  for (Edge e : m.edges()) worst = std::max(worst, std::abs(lcr(q, e) / lcr(p, e) - 1));
  return worst;
}

// The Mobius transformation of the sphere sending a (inside the ball) to 0, then a rotation.
std::vector<Vec3> mobius(const std::vector<Vec3>& x, const Vec3& a, const Eigen::Matrix3d& R) {
  std::vector<Vec3> y;
  for (const Vec3& p : x) {
    const Vec3 d = p - a;
    y.push_back(R * ((1 - a.squaredNorm()) * d / d.squaredNorm() - a));
  }
  return y;
}

TEST(SphereLayout, ReproducesARoundSphereUpToRotation) {
  const TriangleMesh t = icosphere(2);
  const SurfaceMesh m(t);
  EdgeData<double> arcs(static_cast<std::size_t>(m.num_edges()));
  for (Edge e : m.edges()) {
    const Halfedge h = SurfaceMesh::halfedge(e);
    arcs[e] = 2 * std::asin((t.positions[m.tail(h).idx] - t.positions[m.tip(h).idx]).norm() / 2);
  }
  const SphereLayout lay = layout_spherical(m, arcs);
  EXPECT_EQ(lay.components, 1);
  EXPECT_LT(lay.max_mismatch, 1e-13);
  EXPECT_LT(rotation_mismatch(t.positions, lay.vertex.raw()), 1e-13);
  for (Vertex v : m.vertices()) EXPECT_NEAR(lay.vertex[v].norm(), 1, 1e-15);
}

TEST(SphereLayout, LaysOutAnIntrinsicFlippedTriangulation) {
  const TriangleMesh t = icosphere(1);
  SurfaceMesh m(t);
  const auto& p = t.positions;
  auto arc = [&](int a, int b) { return 2 * std::asin((p[a] - p[b]).norm() / 2); };
  // Counter-clockwise, and no spherical angle within 0.1 of 0 or pi (a flip may join two vertices
  // on one great circle with a third).
  auto well_shaped = [&](Face f) {
    const auto v = m.face_vertices(f);
    for (int k = 0; k < 3; ++k) {
      const Vec3 o = p[v[k].idx], b = p[v[(k + 1) % 3].idx], c = p[v[(k + 2) % 3].idx];
      const Vec3 tb = b - o.dot(b) * o, tc = c - o.dot(c) * o;  // tangents at o
      const double angle = std::atan2(tb.cross(tc).norm(), tb.dot(tc));
      if (!(tb.cross(tc).dot(o) > 0) || angle < 0.1 || angle > std::numbers::pi - 0.1) return false;
    }
    return true;
  };
  // Flip every other edge whose quad is convex (both new triangles well shaped): the geodesic
  // triangulation changes, the sphere does not.
  int flipped = 0;
  for (Edge e : m.edges()) {
    if (e.idx % 2) continue;
    const Halfedge h = SurfaceMesh::halfedge(e);
    const Face f = m.face(h), g = m.face(SurfaceMesh::twin(h));
    m.flip(e);
    if (well_shaped(f) && well_shaped(g)) {
      ++flipped;
    } else {
      m.flip(e);
      m.flip(e);
      m.flip(e);  // four flips in all turn the diagonal back to where it was
    }
  }
  ASSERT_GT(flipped, 10);
  EdgeData<double> arcs(static_cast<std::size_t>(m.num_edges()));
  for (Edge e : m.edges()) {
    const Halfedge h = SurfaceMesh::halfedge(e);
    arcs[e] = arc(m.tail(h).idx, m.tip(h).idx);
  }
  const SphereLayout lay = layout_spherical(m, arcs);
  EXPECT_LT(lay.max_mismatch, 1e-13);
  EXPECT_LT(rotation_mismatch(p, lay.vertex.raw()), 1e-13);
  for (Face f : m.faces()) {
    const Halfedge h = m.halfedge(f);
    const Vec3 a = lay.corner[m.corner(h)], b = lay.corner[m.corner(m.next(h))],
               c = lay.corner[m.corner(m.next(m.next(h)))];
    EXPECT_GT((b - a).cross(c - a).dot(a + b + c), 0) << "face " << f.idx;
  }
}

TEST(SphereLayout, RefusesInvalidMetrics) {
  const TriangleMesh t = test::tetrahedron();
  const SurfaceMesh m(t);
  EXPECT_THROW(layout_spherical(m, EdgeData<double>(3, 1.0)), InvalidInput);
  EdgeData<double> arcs(static_cast<std::size_t>(m.num_edges()), 1.0);
  arcs[Edge(0)] = 2.5;  // longer than the other two sides of its faces together
  EXPECT_THROW(layout_spherical(m, arcs), InvalidInput);
}

TEST(SphereMap, InscribedConvexPolyhedronIsItsOwnUniformization) {
  const Vec3 center(1.0, -2.0, 0.5);
  for (int levels : {0, 2, 3}) {
    const TriangleMesh t = icosphere(levels, 3.0, center);
    const SurfaceMesh m(t);
    // Its centroid is already at the centre by symmetry: the image is the radial projection.
    std::vector<Vec3> radial;
    for (const Vec3& p : t.positions) radial.push_back((p - center) / 3);
    for (SphereMethod method : {SphereMethod::spherical_flow, SphereMethod::punctured_plane}) {
      SCOPED_TRACE(::testing::Message() << "levels " << levels << ", " << to_string(method));
      SphereMapOptions o;
      o.method = method;
      const SphereMap map = map_to_sphere(m, t.positions, o);
      ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
      EXPECT_EQ(map.method, method);
      EXPECT_FALSE(map.used_flips);
      EXPECT_EQ(map.flips, 0);
      EXPECT_LE(map.distortion.qc_max, 1.01);
      EXPECT_LT(map.distortion.qc_max - 1, 1e-8);  // in fact exact
      EXPECT_LE(map.centroid.norm(), 1e-6);
      EXPECT_EQ(map.distortion.flipped_faces, 0);
      EXPECT_LT(rotation_mismatch(radial, map.vertex_sphere), 1e-8);
    }
  }
}

// The surface of the cube [-1, 1]^3, each face an n x n grid of squares cut by diagonals all of
// one direction, turned outward.
TriangleMesh cube_grid(int n) {
  TriangleMesh m;
  std::map<std::array<int, 3>, int> index;  // integer coordinates in [0, 2n]^3
  auto vertex = [&](const std::array<int, 3>& c) {
    const auto [it, fresh] = index.try_emplace(c, m.num_vertices());
    if (fresh) m.positions.emplace_back(c[0] / double(n) - 1, c[1] / double(n) - 1, c[2] / double(n) - 1);
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side : {0, 2 * n}) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      for (int i = 0; i < 2 * n; i += 2)
        for (int j = 0; j < 2 * n; j += 2) {
          auto at = [&](int di, int dj) {
            std::array<int, 3> c{};
            c[axis] = side;
            c[a] = i + di;
            c[b] = j + dj;
            return vertex(c);
          };
          const int p00 = at(0, 0), p10 = at(2, 0), p11 = at(2, 2), p01 = at(0, 2);
          const std::array<Triangle, 2> tris = {Triangle{p00, p10, p11}, Triangle{p00, p11, p01}};
          for (Triangle t : tris) {
            const Vec3 &x = m.positions[t[0]], &y = m.positions[t[1]], &z = m.positions[t[2]];
            if ((y - x).cross(z - x).dot(x + y + z) < 0) std::swap(t[1], t[2]);
            m.triangles.push_back(t);
          }
        }
    }
  return m;
}

// The punctured-plane flow starts from the inversion about the pole, which takes an inscribed
// polyhedron's vertices onto a plane: no Newton step is needed. On a cube of planar grids, a
// square next to a pole inside a face has its far corner on a circle through the pole: inverted,
// the triangle there is degenerate, so the flow starts from the input metric instead. The link
// edge across from that corner is then at a Delaunay tie, and with such a pole the flow stalls
// (66 of the 98 vertices). Every star there has the same smallest angle, pi/4, so the vertices
// are renumbered to put the face centre (-1, 0, 0) first, which the star angle alone would pick;
// the default pole, whose link edges' Delaunay margins count too, is a corner, where the flow
// converges from the inversion without flips. Given the face centre as the pole, the map goes
// on to the default pole when that flow stalls, and says so.
TEST(SphereMap, InversionAboutThePoleIsTheStart) {
  for (int levels : {0, 2, 3}) {
    SCOPED_TRACE(::testing::Message() << "levels " << levels);
    const TriangleMesh t = icosphere(levels, 3.0, Vec3(1.0, -2.0, 0.5));
    const SphereMap map = map_to_sphere(SurfaceMesh(t), t.positions);
    ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
    EXPECT_EQ(map.method, SphereMethod::punctured_plane);
    EXPECT_TRUE(map.inverted_start);
    EXPECT_EQ(map.newton_iterations, 0);
    EXPECT_LE(map.max_curvature_error, 1e-10);
  }
  {
    const TriangleMesh t = read_mesh(test::data_dir() / "spot_lowres.obj").mesh;
    const SphereMap map = map_to_sphere(SurfaceMesh(t), t.positions);
    ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
    EXPECT_TRUE(map.inverted_start);
    EXPECT_GT(map.newton_iterations, 0);
  }
  TriangleMesh t = cube_grid(4);
  {
    const auto centre = static_cast<int>(
        std::find(t.positions.begin(), t.positions.end(), Vec3(-1, 0, 0)) - t.positions.begin());
    ASSERT_LT(centre, t.num_vertices());
    std::swap(t.positions[0], t.positions[static_cast<std::size_t>(centre)]);
    for (Triangle& tri : t.triangles)
      for (int& v : tri) v = v == 0 ? centre : v == centre ? 0 : v;
  }
  const SurfaceMesh m(t);
  ASSERT_EQ(m.num_vertices() - m.num_edges() + m.num_faces(), 2);
  auto vertex_at = [&](const Vec3& p) {
    return static_cast<int>(std::find(t.positions.begin(), t.positions.end(), p) -
                            t.positions.begin());
  };
  SphereMapOptions o;
  o.tolerance = 1e-12;
  SphereMap by_default;  // the -1 run, first
  // The face centre twice: with flips allowed, then without (the hand-over needs none).
  for (const auto& [pole, flips] : {std::pair{-1, true}, std::pair{vertex_at(Vec3(-1, -0.5, -0.5)), true},
                                   std::pair{0, true}, std::pair{0, false}}) {
    o.allow_flips = flips;
    SCOPED_TRACE(::testing::Message() << "pole " << pole << (flips ? "" : ", no flips"));
    ASSERT_LT(pole, t.num_vertices());
    o.pole = pole;
    const SphereMap map = map_to_sphere(m, t.positions, o);
    ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
    if (pole == 0) {
      // The face centre, given: its flow stalls, and the default pole takes over, giving the
      // default run's image to the bit (the same flow from the same pole).
      EXPECT_EQ(map.requested_pole, 0);
      EXPECT_EQ(map.pole, by_default.pole);
      EXPECT_TRUE(map.inverted_start);
      EXPECT_EQ(map.vertex_sphere, by_default.vertex_sphere);
    } else if (pole > 0) {
      EXPECT_EQ(map.pole, pole);
      EXPECT_EQ(map.requested_pole, -1);
      EXPECT_FALSE(map.inverted_start);
    } else {
      EXPECT_NE(map.pole, 0);  // not the face centre
      EXPECT_EQ(map.requested_pole, -1);
      EXPECT_LE(map.newton_iterations, 6);
      EXPECT_TRUE(map.inverted_start);
      by_default = map;
    }
    EXPECT_FALSE(map.used_flips);
    EXPECT_EQ(map.distortion.flipped_faces, 0);
    EXPECT_LE(map.centroid.norm(), 1e-6);
    EXPECT_LT(cross_ratio_mismatch(m, t.positions, map.vertex_sphere), 1e-9);
  }
}

// The cross ratios are as exact as the flow: their error is about the curvature error times the
// inverse Hessian's norm (some 1e2 here), so the tests below ask for curvature within 1e-12.
TEST(SphereMap, ExactMapKeepsEveryLengthCrossRatio) {
  const TriangleMesh t = read_mesh(test::data_dir() / "spot_lowres.obj").mesh;
  const SurfaceMesh m(t);
  SphereMapOptions o;
  o.tolerance = 1e-12;
  const SphereMap map = map_to_sphere(m, t.positions, o);
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  ASSERT_FALSE(map.used_flips);
  EXPECT_LE(map.max_curvature_error, 1e-12);
  EXPECT_LT(cross_ratio_mismatch(m, t.positions, map.vertex_sphere), 1e-9);
  EXPECT_EQ(map.distortion.flipped_faces, 0);
  EXPECT_LT(map.layout_mismatch, 1e-10);
}

TEST(SphereMap, SphericalFlowAndPuncturedPlaneAgree) {
  // On a triangulation where both are exact, both realise the input's length cross ratios, which
  // fix the image up to a Mobius transformation; normalised, they agree up to rotation.
  const TriangleMesh t = read_mesh(test::data_dir() / "spot_lowres.obj").mesh;
  const SurfaceMesh m(t);
  SphereMapOptions o;
  o.tolerance = 1e-12;
  o.method = SphereMethod::spherical_flow;
  const SphereMap a = map_to_sphere(m, t.positions, o);
  o.method = SphereMethod::punctured_plane;
  const SphereMap b = map_to_sphere(m, t.positions, o);
  ASSERT_EQ(a.status, FlowStatus::converged) << a.message;
  ASSERT_EQ(b.status, FlowStatus::converged) << b.message;
  EXPECT_EQ(a.method, SphereMethod::spherical_flow);
  EXPECT_EQ(b.method, SphereMethod::punctured_plane);
  ASSERT_FALSE(a.used_flips || b.used_flips);
  EXPECT_GE(b.pole, 0);
  EXPECT_LT(cross_ratio_mismatch(m, t.positions, b.vertex_sphere), 1e-9);
  EXPECT_LT(rotation_mismatch(a.vertex_sphere, b.vertex_sphere), 1e-9);
  EXPECT_NEAR(a.distortion.qc_mean, b.distortion.qc_mean, 1e-8);
}

// map_to_sphere_lent: the punctured flow runs with the mesh taken apart, which comes back handle
// for handle; the map is map_to_sphere's to the bit. Also where the flow does not converge (one
// Newton step allowed), where it flips (bunny_slivers' start), and for a mesh not as constructed
// (flipped first), which is not taken apart.
TEST(SphereMap, LentMeshComesBackHandleForHandle) {
  struct Case {
    TriangleMesh t;
    int max_iterations;
    bool flip_first;
  };
  const TriangleMesh spot = read_mesh(test::data_dir() / "spot_lowres.obj").mesh;
  std::vector<Case> cases = {{spot, 200, false}, {spot, 1, false}, {spot, 200, true}};
  const std::filesystem::path slivers = test::shared_meshes_dir() / "bunny_slivers.off";
  if (std::filesystem::exists(slivers))
    cases.push_back({read_mesh(slivers).mesh, 200, false});
  else
    std::printf("[ SKIPPED  ] bunny_slivers.off: ../shared/meshes not found\n");
  for (const Case& c : cases) {
    SCOPED_TRACE(c.max_iterations);
    SurfaceMesh original(c.t);
    if (c.flip_first)
      for (Edge e : original.edges())
        if (original.flip(e)) break;
    SurfaceMesh lent = original;
    SphereMapOptions o;
    o.method = SphereMethod::punctured_plane;
    o.max_iterations = c.max_iterations;
    const SphereMap a = map_to_sphere(original, c.t.positions, o);
    const SphereMap b = map_to_sphere_lent(lent, c.t.positions, o);
    test::expect_same_handles(lent, original);
    EXPECT_EQ(lent.as_constructed(), !c.flip_first);
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.newton_iterations, b.newton_iterations);
    EXPECT_EQ(a.used_flips, b.used_flips);
    EXPECT_EQ(a.pole, b.pole);
    ASSERT_EQ(a.vertex_sphere.size(), b.vertex_sphere.size());
    for (std::size_t v = 0; v < a.vertex_sphere.size(); ++v)
      ASSERT_EQ(a.vertex_sphere[v], b.vertex_sphere[v]) << v;
    ASSERT_EQ(a.corner_uv.size(), b.corner_uv.size());
    for (std::size_t k = 0; k < a.corner_uv.size(); ++k) ASSERT_EQ(a.corner_uv[k], b.corner_uv[k]);
    if (c.max_iterations == 1) {
      EXPECT_NE(b.status, FlowStatus::converged);
    } else {
      EXPECT_EQ(b.status, FlowStatus::converged) << b.message;
    }
  }
}

TEST(SphereMap, InvariantUnderRigidMotionAndScale) {
  const TriangleMesh t = read_mesh(test::data_dir() / "spot_lowres.obj").mesh;
  const SurfaceMesh m(t);
  TriangleMesh moved = t;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(2.3, Eigen::Vector3d(1, -0.4, 0.7).normalized()).matrix();
  for (Vec3& p : moved.positions) p = 7.25 * (R * p) + Vec3(-3, 5, 11);
  const SphereMap a = map_to_sphere(m, t.positions);
  const SphereMap b = map_to_sphere(m, moved.positions);
  ASSERT_EQ(a.status, FlowStatus::converged) << a.message;
  ASSERT_EQ(b.status, FlowStatus::converged) << b.message;
  EXPECT_LT(rotation_mismatch(a.vertex_sphere, b.vertex_sphere), 1e-8);
  for (Face f : m.faces())
    EXPECT_NEAR(a.distortion.face_qc[f.idx], b.distortion.face_qc[f.idx], 1e-8) << "face " << f.idx;
}

TEST(MobiusCentering, CentroidIsZeroAndTheNormalisationUniqueUpToRotation) {
  const TriangleMesh t = read_mesh(test::data_dir() / "spot_lowres.obj").mesh;
  const SurfaceMesh m(t);
  const SphereMap map = map_to_sphere(m, t.positions);
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  const std::vector<double> w = vertex_weights(t);
  EXPECT_LT(weighted_centroid(map.vertex_sphere, w).norm(), 1e-12);
  EXPECT_LT((weighted_centroid(map.vertex_sphere, w) - map.centroid).norm(), 1e-15);
  // Already centred: nothing to do.
  std::vector<Vec3> same = map.vertex_sphere;
  EXPECT_EQ(center_mobius(same, w).iterations, 0);
  // Any Mobius transformation of the image normalises back to it, up to rotation.
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  for (double r : {0.3, 0.6, 0.9}) {
    const Vec3 a = r * Vec3(normal(rng), normal(rng), normal(rng)).normalized();
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(normal(rng), Vec3(normal(rng), normal(rng), normal(rng)).normalized())
            .matrix();
    std::vector<Vec3> x = mobius(map.vertex_sphere, a, R);
    for (const Vec3& p : x) ASSERT_NEAR(p.norm(), 1, 1e-12);
    ASSERT_GT(weighted_centroid(x, w).norm(), 0.1 * r);
    const MobiusCentering c = center_mobius(x, w);
    EXPECT_TRUE(c.converged);
    EXPECT_LT(c.iterations, 20);
    EXPECT_LT(c.centroid.norm(), 1e-12);
    EXPECT_LT(weighted_centroid(x, w).norm(), 1e-12);
    EXPECT_LT(rotation_mismatch(map.vertex_sphere, x), 1e-9) << "|a| = " << r;
  }
}

TEST(MobiusCentering, RefusesBadWeights) {
  std::vector<Vec3> x = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  EXPECT_THROW(center_mobius(x, std::vector<double>{1, 1}), InvalidInput);
  EXPECT_THROW(center_mobius(x, std::vector<double>{1, -1, 1}), InvalidInput);
  EXPECT_THROW(center_mobius(x, std::vector<double>{0, 0, 0}), InvalidInput);
  EXPECT_THROW(center_mobius(x, std::vector<double>{1, NAN, 1}), InvalidInput);
}

TEST(SphereMap, RefusesOtherTopologiesAndBadPoles) {
  const TriangleMesh torus = test::torus(8, 6);
  EXPECT_THROW(map_to_sphere(SurfaceMesh(torus), torus.positions), TopologyError);
  const TriangleMesh disk = test::grid(3, 3);
  EXPECT_THROW(map_to_sphere(SurfaceMesh(disk), disk.positions), TopologyError);
  TriangleMesh two = test::tetrahedron();
  for (const Triangle& f : test::tetrahedron().triangles)
    two.triangles.push_back({f[0] + 4, f[1] + 4, f[2] + 4});
  for (const Vec3& p : test::tetrahedron().positions) two.positions.push_back(p + Vec3(5, 0, 0));
  EXPECT_THROW(map_to_sphere(SurfaceMesh(two), two.positions), TopologyError);
  const TriangleMesh tet = test::tetrahedron();
  SphereMapOptions o;
  o.method = SphereMethod::punctured_plane;
  o.pole = 4;
  EXPECT_THROW(map_to_sphere(SurfaceMesh(tet), tet.positions, o), InvalidInput);
  o.pole = -2;  // only -1 means "choose"
  EXPECT_THROW(map_to_sphere(SurfaceMesh(tet), tet.positions, o), InvalidInput);
}

TEST(SphereMap, UnreferencedVerticesStayAtTheOrigin) {
  TriangleMesh t = read_mesh(test::data_dir() / "spot_lowres.obj").mesh;
  const SphereMap plain = map_to_sphere(SurfaceMesh(t), t.positions);
  t.positions.emplace_back(10, 10, 10);
  const SurfaceMesh m(t);
  for (SphereMethod method : {SphereMethod::spherical_flow, SphereMethod::punctured_plane}) {
    SphereMapOptions o;
    o.method = method;
    const SphereMap map = map_to_sphere(m, t.positions, o);
    ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
    EXPECT_EQ(map.vertex_sphere.back(), Vec3::Zero());
    EXPECT_EQ(map.vertex_uv.back(), Vec2::Zero());
    EXPECT_LT(map.centroid.norm(), 1e-12);
    std::vector<Vec3> x = map.vertex_sphere;
    x.pop_back();
    EXPECT_LT(rotation_mismatch(plain.vertex_sphere, x), 1e-8) << to_string(method);
  }
}

TEST(SphereMap, UvIsTheStereographicProjectionFromTheNorthPole) {
  const TriangleMesh t = read_mesh(test::data_dir() / "spot_lowres.obj").mesh;
  const SurfaceMesh m(t);
  const SphereMap map = map_to_sphere(m, t.positions);
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  ASSERT_EQ(map.corner_uv.size(), 3 * t.triangles.size());
  for (Vertex v : m.vertices()) {
    const Vec2 uv = map.vertex_uv[v.idx];
    ASSERT_TRUE(uv.allFinite());
    const double r2 = uv.squaredNorm();
    const Vec3 back = Vec3(2 * uv.x(), -2 * uv.y(), r2 - 1) / (1 + r2);
    EXPECT_LT((back - map.vertex_sphere[v.idx]).norm(), 1e-12) << "vertex " << v.idx;
  }
  // The north pole is the centre of the largest image face, which covers the outside in uv.
  Face largest;
  double area = -1;
  for (Face f : m.faces()) {
    const auto v = m.face_vertices(f);
    const auto& x = map.vertex_sphere;
    const double a = (x[v[1].idx] - x[v[0].idx]).cross(x[v[2].idx] - x[v[0].idx]).norm();
    if (a > area) {
      area = a;
      largest = f;
    }
  }
  const auto v = m.face_vertices(largest);
  const Vec3 c =
      map.vertex_sphere[v[0].idx] + map.vertex_sphere[v[1].idx] + map.vertex_sphere[v[2].idx];
  EXPECT_LT((c.normalized() - Vec3(0, 0, 1)).norm(), 1e-12);
  const Vec2 a = map.corner_uv[3 * largest.idx], b = map.corner_uv[3 * largest.idx + 1],
             d = map.corner_uv[3 * largest.idx + 2];
  EXPECT_LT((b - a).x() * (d - a).y() - (b - a).y() * (d - a).x(), 0);
}

TEST(SphereMap, CliWritesTheImageOnTheUnitSphereAndTheCentroid) {
  const auto tmp =
      std::filesystem::temp_directory_path() / ("ricci_sphere_" + std::to_string(::getpid()));
  std::filesystem::create_directories(tmp);
  const std::string cmd = "'" + test::cli_path().string() + "' map '" +
                          (test::data_dir() / "spot_lowres.obj").string() + "' --quiet -o '" +
                          (tmp / "uv.obj").string() + "' --domain-out '" +
                          (tmp / "sphere.obj").string() + "' --report '" +
                          (tmp / "report.json").string() + "'";  // --to auto: a sphere
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(tmp / "report.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["status"], "converged");
  EXPECT_EQ(j["target"], "sphere");
  ASSERT_EQ(j["centroid"].size(), 3u);
  EXPECT_LT(std::hypot(j["centroid"][0].get<double>(), j["centroid"][1].get<double>(),
                       j["centroid"][2].get<double>()),
            1e-10);
  EXPECT_EQ(j["distortion"]["flipped_faces"], 0);
  const TriangleMesh sphere = read_mesh(tmp / "sphere.obj").mesh;
  const TriangleMesh input = read_mesh(test::data_dir() / "spot_lowres.obj").mesh;
  ASSERT_EQ(sphere.num_vertices(), input.num_vertices());
  EXPECT_EQ(sphere.triangles, input.triangles);
  for (const Vec3& p : sphere.positions) EXPECT_NEAR(p.norm(), 1, 1e-6);
  std::filesystem::remove_all(tmp);
}

// Every closed genus-0 mesh of ../shared/meshes: converged, centred, no face turned inward. Those
// whose spherical flow converges on the input triangulation are exact (every length cross ratio
// kept); the others (slivers of up to 180 degrees block it) take the punctured plane with Ptolemy
// flips, and the few input faces that come out inward in that straight drawing are repaired.
struct SharedCase {
  const char* file;
  bool exact;  // the spherical flow converges on the input triangulation
};

class SharedSphere : public ::testing::TestWithParam<SharedCase> {};

TEST_P(SharedSphere, CentredWithNoFaceTurnedInward) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  const SharedCase c = GetParam();
  const TriangleMesh t = read_mesh(dir / c.file).mesh;
  const SurfaceMesh m(t);
  const SphereMap map = map_to_sphere(m, t.positions);
  ASSERT_EQ(map.status, FlowStatus::converged) << map.message;
  EXPECT_LE(map.max_curvature_error, 1e-10);
  EXPECT_LE(map.centroid.norm(), 1e-6);
  EXPECT_LE(weighted_centroid(map.vertex_sphere, vertex_weights(t)).norm(), 1e-6);
  EXPECT_EQ(map.distortion.flipped_faces, 0);
  EXPECT_EQ(map.distortion.degenerate_faces, 0);
  EXPECT_TRUE(map.crowded_faces.empty());
  for (const Vec3& p : map.vertex_sphere) ASSERT_NEAR(p.norm(), 1, 1e-12);
  for (const Vec2& uv : map.vertex_uv) ASSERT_TRUE(uv.allFinite());
  EXPECT_EQ(map.used_flips, !c.exact);
  EXPECT_EQ(map.method, SphereMethod::punctured_plane);  // the default
  if (c.exact) {
    EXPECT_LT(cross_ratio_mismatch(m, t.positions, map.vertex_sphere), 1e-6);
  } else {
    EXPECT_GT(map.flips, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Meshes, SharedSphere,
    ::testing::Values(SharedCase{"icosahedron_binary.stl", true},
                      SharedCase{"spot_lowres.obj", true}, SharedCase{"maxplanck_25k.off", false},
                      SharedCase{"horse.ply", false}, SharedCase{"turbineblade.ply", false},
                      SharedCase{"amo.off", true}, SharedCase{"bunny_slivers.off", false}),
    [](const ::testing::TestParamInfo<SharedCase>& p) {
      std::string name = p.param.file;
      std::replace_if(
          name.begin(), name.end(), [](char ch) { return !std::isalnum(ch); }, '_');
      return name;
    });

}  // namespace
}  // namespace ricci
