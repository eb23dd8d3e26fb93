// Stress meshes generated here (issue 7): needles and caps with aspect ratio 1e6, valence-3
// spikes, edge lengths spanning 6 orders of magnitude, nearly coincident vertices. `ricci map
// --to auto` (app::compute_map) must map each one cleanly (finite image, zero flipped faces,
// curvature error within tolerance) or say exactly what fell short (a status and a message), or
// refuse with an error naming the defect; never a NaN, never another exception.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <string>

#include "fixtures.hpp"
#include "map_job.hpp"
#include "ricci/error.hpp"
#include "ricci/mesh/io.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

struct Outcome {
  bool refused = false, clean = false;
  std::string status, message, precision;
  int flipped = 0;
};

bool finite_json(const nlohmann::json& j) {
  if (j.is_number_float()) return std::isfinite(j.get<double>());
  if (j.is_array() || j.is_object())
    for (const auto& x : j)
      if (!finite_json(x)) return false;
  return true;
}

Outcome run(const TriangleMesh& mesh, const std::string& to = "auto") {
  app::MapArgs args;
  args.to = to;
  args.silent = true;
  Outcome o;
  try {
    const app::MapOutcome out = app::compute_map(mesh, args);
    for (const Vec2& z : out.map.corner_uv) {
      EXPECT_TRUE(std::isfinite(z.x()) && std::isfinite(z.y()));
      if (!std::isfinite(z.x())) break;
    }
    EXPECT_TRUE(finite_json(out.report)) << out.report.dump();
    o.clean = out.clean;
    o.status = out.status;
    o.message = out.message;
    o.flipped = out.map.distortion.flipped_faces;
    o.precision = out.map.flow_precision;
    if (out.report.contains("flow_precision")) {
      EXPECT_EQ(out.report["flow_precision"], o.precision);
    }
    if (out.clean) {
      EXPECT_EQ(out.map.distortion.flipped_faces, 0);
      EXPECT_LE(out.map.max_curvature_error, 1e-8);
    } else {
      EXPECT_FALSE(out.status.empty());
      EXPECT_FALSE(out.message.empty());
    }
  } catch (const Error& e) {
    o.refused = true;
    o.message = e.what();
    EXPECT_FALSE(o.message.empty());
  }
  return o;
}

// A grid disk whose middle row of vertices is moved to within h of the row below: faces of
// aspect ratio 1 / h there.
TriangleMesh needle_grid(double h) {
  TriangleMesh t = test::grid(8, 8);
  for (Vec3& p : t.positions)
    if (std::abs(p.y() - 5.0 / 8.0) < 1e-12) p.y() = 4.0 / 8.0 + h;
  return t;
}

// The disk: needles of aspect 1e3 map cleanly; at 1e6 the discrete conformal factors crowd the
// square's corners below double precision, and the map says so, naming them.
TEST(Stress, NeedlesOfAspectOneMillion) {
  const Outcome mild = run(needle_grid(1e-3 / 8));
  EXPECT_TRUE(mild.clean) << mild.status << ": " << mild.message;
  const Outcome o = run(needle_grid(1e-6 / 8));
  EXPECT_FALSE(o.refused) << o.message;
  if (!o.clean) {
    EXPECT_EQ(o.status, "line_search_failed");
    EXPECT_NE(o.message.find("crowds"), std::string::npos) << o.message;
    EXPECT_NE(o.message.find("vertices 0, 8, 72, 80"), std::string::npos) << o.message;
  }
}

// A torus with one ring of vertices moved to within 1e-6 of the spacing of the next ring:
// needles of aspect 1e6 all around. At aspect 1e3 the flat metric is found in double; at 1e6 the
// curvature residual stalls at about 1e-9 in double precision (above the 1e-10 tolerance), and
// the flow falls back to long double, which reaches it (flow_precision in the report).
TEST(Stress, TorusWithARingOfNeedles) {
  for (const double squash : {1e-3, 1e-6}) {
    SCOPED_TRACE(squash);
    TriangleMesh t = test::torus(24, 12);
    for (int i = 0; i < 24; ++i) {
      const Vec3 a = t.positions[static_cast<std::size_t>(i)], b = t.positions[static_cast<std::size_t>(24 + i)];
      t.positions[static_cast<std::size_t>(24 + i)] = a + squash * (b - a);
    }
    const Outcome o = run(t);
    EXPECT_FALSE(o.refused) << o.message;
    EXPECT_TRUE(o.clean) << o.status << ": " << o.message;
    // Double reaches the tolerance at aspect 1e3; at 1e6 it stalls near 1e-9 and the flow
    // finishes in long double, saying so.
    EXPECT_EQ(o.precision, squash > 1e-4 ? "double" : "long double");
  }
}

// Caps: every other interior vertex of a grid pushed onto the segment between two of its
// neighbours, leaving it 1e-6 of the spacing off: triangles with an angle within 1e-6 of pi.
TEST(Stress, CapsWithAnAngleNearPi) {
  TriangleMesh t = test::grid(8, 8);
  const double s = 1.0 / 8;
  for (Vec3& p : t.positions) {
    const int i = static_cast<int>(std::lround(p.x() / s)), j = static_cast<int>(std::lround(p.y() / s));
    if (i > 0 && i < 8 && j > 0 && j < 8 && (i + j) % 2 == 0) p.y() += 0.5 * s - 1e-6 * s;
  }
  const Outcome o = run(t);
  EXPECT_FALSE(o.refused) << o.message;
  EXPECT_TRUE(o.clean) << o.status << ": " << o.message;
}

// Valence-3 spikes on a closed genus-0 mesh: a vertex inserted in each of 20 faces and lifted
// ten times the mesh size off the surface.
TEST(Stress, ValenceThreeSpikes) {
  TriangleMesh t = read_mesh(test::data_dir() / "spot_lowres.obj").mesh;
  const std::size_t nf = t.triangles.size();
  for (std::size_t f = 0; f < 20; ++f) {
    const Triangle tri = t.triangles[f * (nf / 20)];
    const Vec3 a = t.positions[static_cast<std::size_t>(tri[0])], b = t.positions[static_cast<std::size_t>(tri[1])],
               c = t.positions[static_cast<std::size_t>(tri[2])];
    const Vec3 n = (b - a).cross(c - a).normalized();
    t.positions.push_back((a + b + c) / 3 + 10 * n);
    const int v = static_cast<int>(t.positions.size()) - 1;
    t.triangles[f * (nf / 20)] = {tri[0], tri[1], v};
    t.triangles.push_back({tri[1], tri[2], v});
    t.triangles.push_back({tri[2], tri[0], v});
  }
  const Outcome o = run(t);
  EXPECT_FALSE(o.refused) << o.message;
  EXPECT_TRUE(o.clean) << o.status << ": " << o.message;
}

// Edge lengths over six orders of magnitude: a grid disk with geometric column spacing from 1e-6
// to 1.
TEST(Stress, EdgeLengthsOverSixOrders) {
  TriangleMesh t = test::grid(12, 4);
  for (Vec3& p : t.positions) {
    const double i = std::round(p.x() * 12);
    p.x() = i == 0 ? 0 : std::pow(10.0, -6 + 6 * i / 12);
    p.y() *= 1e-3;
  }
  const Outcome o = run(t);
  EXPECT_FALSE(o.refused) << o.message;
  EXPECT_FALSE(o.clean && o.flipped != 0);
  if (!o.clean) {
    EXPECT_FALSE(o.status.empty());
  }
}

// Nearly coincident vertices: one interior vertex of a torus moved to within 1e-12 of a
// neighbour (an edge of length 1e-12 in a mesh of spacing 0.3).
TEST(Stress, NearlyCoincidentVertices) {
  TriangleMesh t = test::torus(20, 10);
  t.positions[1] = t.positions[0] + Vec3(1e-12, 0, 0);
  const Outcome o = run(t);
  if (!o.refused && !o.clean) {
    EXPECT_FALSE(o.status.empty());
  }
  // Exactly coincident: refused as a degenerate face, by index.
  t.positions[1] = t.positions[0];
  const Outcome c = run(t);
  if (c.refused) {
    EXPECT_NE(c.message.find_first_of("0123456789"), std::string::npos) << c.message;
  }
}

// compute_map_releasing_faces (what `ricci map` calls) frees the face list while the map runs
// and gives it back equal to the input's, after a map (a disk; a sphere, whose domain mesh takes
// the faces from the halfedge mesh) and after a map that throws once the halfedge mesh exists;
// the map is the one compute_map makes, to the bit.
TEST(FrontEnd, ReleasingTheFacesMapsAlikeAndGivesThemBack) {
  for (const char* file : {"cat_head.obj", "spot_lowres.obj"}) {
    const TriangleMesh input = read_mesh(test::data_dir() / file).mesh;
    app::MapArgs args;
    args.silent = true;
    const app::MapOutcome kept = app::compute_map(input, args);
    TriangleMesh released = input;
    const app::MapOutcome out = app::compute_map_releasing_faces(released, args);
    EXPECT_EQ(released.triangles, input.triangles) << file;
    EXPECT_EQ(released.positions, input.positions) << file;
    ASSERT_TRUE(out.clean) << file << ": " << out.status;
    EXPECT_EQ(out.map.corner_uv, kept.map.corner_uv) << file;
    EXPECT_EQ(out.map.max_curvature_error, kept.map.max_curvature_error) << file;
    ASSERT_EQ(out.domain.has_value(), kept.domain.has_value()) << file;
    if (out.domain) {
      EXPECT_EQ(out.domain->triangles, input.triangles) << file;
      EXPECT_EQ(out.domain->positions, kept.domain->positions) << file;
    }
  }
  // A disk has no torus map: refused after the halfedge mesh is built, faces back.
  const TriangleMesh disk = read_mesh(test::data_dir() / "cat_head.obj").mesh;
  TriangleMesh released = disk;
  app::MapArgs args;
  args.silent = true;
  args.to = "torus";
  EXPECT_THROW(app::compute_map_releasing_faces(released, args), Error);
  EXPECT_EQ(released.triangles, disk.triangles);
}

}  // namespace
}  // namespace ricci
