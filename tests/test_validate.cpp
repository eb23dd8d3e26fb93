// Validation and repair: synthetic defects with known answers, then the deliberately broken real
// meshes of ../shared/meshes against the defect counts measured in their INDEX.tsv notes.
#include <gtest/gtest.h>

#include "fixtures.hpp"
#include "ricci/error.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/repair.hpp"
#include "ricci/mesh/surface_mesh.hpp"
#include "ricci/mesh/topology_summary.hpp"
#include "ricci/mesh/validate.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

TEST(Validate, CleanMeshesHaveNoDefects) {
  for (const TriangleMesh& m : {test::grid(5, 4), test::torus(6, 5), test::tetrahedron()}) {
    const ValidationReport r = validate_mesh(m);
    EXPECT_TRUE(r.is_oriented_manifold());
    EXPECT_TRUE(r.describe().empty());
    EXPECT_TRUE(r.orientable);
    EXPECT_EQ(r.components, 1);
    EXPECT_NO_THROW(require_manifold(r, "test"));
  }
}

TEST(Validate, FindsEachDefectWithItsElements) {
  TriangleMesh m = test::grid(2, 1);         // vertices 0..5, faces 0..3
  m.positions.emplace_back(0.25, 0.0, 0.0);  // 6: on the edge 0-1, used by a zero-area face
  m.positions.emplace_back(0.0, 0.0, 0.0);   // 7: duplicate of vertex 0, unreferenced
  m.triangles.push_back({0, 6, 1});          // 4: zero area (collinear)
  m.triangles.push_back({2, 5, 5});          // 5: repeats a vertex
  m.triangles.push_back({1, 4, 0});          // 6: same vertices as face 0 (and misoriented)
  const ValidationReport r = validate_mesh(m);
  EXPECT_EQ(r.degenerate_faces, std::vector<int>{4});
  EXPECT_EQ(r.repeated_vertex_faces, std::vector<int>{5});
  EXPECT_EQ(r.duplicate_faces, std::vector<int>{6});
  EXPECT_EQ(r.duplicate_vertices, std::vector<int>{7});
  EXPECT_EQ(r.unreferenced_vertices, std::vector<int>{7});
  EXPECT_FALSE(r.is_oriented_manifold());
  try {
    require_manifold(r, "flow");
    FAIL();
  } catch (const TopologyError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("flow:"), std::string::npos);
    EXPECT_NE(msg.find("zero-area faces, faces: 4"), std::string::npos) << msg;
    EXPECT_NE(msg.find("repeat a vertex, faces: 5"), std::string::npos) << msg;
    EXPECT_NE(msg.find("ricci repair"), std::string::npos) << msg;
  }
}

TEST(Validate, SliversAreNotDegenerate) {
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0.5, 1e-9, 0}};
  m.triangles = {{0, 1, 2}};
  EXPECT_TRUE(validate_mesh(m).degenerate_faces.empty());
  m.positions[2].y() = 0;
  EXPECT_EQ(validate_mesh(m).degenerate_faces.size(), 1u);
}

// manifold_mesh skips the full validation for valid input: on random defects (faces dropped,
// reversed, repeated, added, collapsed to zero area, indices out of range) it must accept exactly
// what require_manifold(validate_mesh()) accepts, with the same message where it refuses.
TEST(Validate, ManifoldMeshAgreesWithTheFullValidation) {
  unsigned state = 77;
  auto random = [&state](unsigned n) {
    state = state * 1103515245u + 12345u;
    return static_cast<int>((state >> 8) % n);
  };
  int accepted = 0, refused = 0;
  for (int trial = 0; trial < 600; ++trial) {
    TriangleMesh m = trial % 2 ? test::torus(6, 5) : test::grid(5, 4);
    const int defects = random(4);
    for (int d = 0; d < defects; ++d) {
      const int nf = m.num_faces(), nv = m.num_vertices();
      Triangle& t = m.triangles[static_cast<std::size_t>(random(static_cast<unsigned>(nf)))];
      switch (random(7)) {
        case 0:
          m.triangles.erase(m.triangles.begin() + random(static_cast<unsigned>(nf)));
          break;
        case 1:
          std::swap(t[0], t[1]);
          break;
        case 2:
          m.triangles.push_back(t);
          break;
        case 3:
          m.triangles.push_back({t[0], t[2], t[1]});
          break;
        case 4:
          m.triangles.push_back({random(static_cast<unsigned>(nv)),
                                 random(static_cast<unsigned>(nv)),
                                 random(static_cast<unsigned>(nv))});
          break;
        case 5:
          m.positions[t[2]] = (m.positions[t[0]] + m.positions[t[1]]) / 2;
          break;
        default:
          t[random(3)] = trial % 3 ? nv : -1;
          break;
      }
    }
    std::string full, fast;
    bool full_ok = true, fast_ok = true;
    try {
      require_manifold(validate_mesh(m), "test");
    } catch (const TopologyError& e) {
      full_ok = false;
      full = e.what();
    }
    try {
      const SurfaceMesh s = manifold_mesh(m, "test");
      EXPECT_EQ(s.triangles(), m.triangles);
    } catch (const TopologyError& e) {
      fast_ok = false;
      fast = e.what();
    }
    ASSERT_EQ(full_ok, fast_ok) << "trial " << trial << ": " << full << fast;
    EXPECT_EQ(full, fast) << "trial " << trial;
    (full_ok ? accepted : refused)++;
  }
  EXPECT_GT(accepted, 100);
  EXPECT_GT(refused, 200);
}

TEST(Validate, MoebiusStripIsNotOrientable) {
  // A strip of 5 quads closed with a half twist.
  TriangleMesh m;
  const int n = 5;
  for (int i = 0; i < n; ++i) {
    m.positions.emplace_back(i, 0, 0);
    m.positions.emplace_back(i, 1, 0);
  }
  for (int i = 0; i < n; ++i) {
    int a = 2 * i, b = 2 * i + 1, c = 2 * ((i + 1) % n), d = 2 * ((i + 1) % n) + 1;
    if (i == n - 1) std::swap(c, d);
    m.triangles.push_back({a, c, d});
    m.triangles.push_back({a, d, b});
  }
  const ValidationReport r = validate_mesh(m);
  EXPECT_FALSE(r.orientable);
  EXPECT_FALSE(r.misoriented_edges.empty());
  const TopologySummary t = summarize_topology(m);
  EXPECT_EQ(t.boundaries, 1);
  EXPECT_FALSE(t.orientable);
  EXPECT_EQ(t.per_component[0].crosscaps, 1);
  const RepairResult fixed = repair_mesh(m);
  EXPECT_FALSE(fixed.remaining.empty());  // no unambiguous fix
}

TEST(Repair, WeldsSoupReorientsAndDropsJunk) {
  // Two triangles of the unit square as an unwelded soup, the second reversed, plus junk.
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 0, 0}, {1, 1, 0}, {0, 1, 0}, {5, 5, 5}};
  m.triangles = {{0, 1, 2}, {3, 5, 4}, {0, 1, 1}};
  const RepairResult r = repair_mesh(m);
  EXPECT_EQ(r.welded_vertices, 2);
  EXPECT_EQ(r.removed_degenerate_faces, 1);
  EXPECT_EQ(r.flipped_faces, 1);
  EXPECT_EQ(r.removed_unreferenced, 1);
  EXPECT_TRUE(r.remaining.empty());
  ASSERT_EQ(r.mesh.num_vertices(), 4);
  ASSERT_EQ(r.mesh.num_faces(), 2);
  EXPECT_EQ(r.vertex_map[3], r.vertex_map[0]);
  EXPECT_EQ(r.vertex_map[6], -1);
  EXPECT_EQ(r.face_origin, (std::vector<int>{0, 1}));
  const SurfaceMesh sm(r.mesh);
  EXPECT_EQ(sm.euler_characteristic(), 1);
  // Orientation kept from the majority: both faces now have positive signed area in the plane.
  for (const Triangle& t : r.mesh.triangles) {
    const Vec3 a = r.mesh.positions[t[1]] - r.mesh.positions[t[0]];
    const Vec3 b = r.mesh.positions[t[2]] - r.mesh.positions[t[0]];
    EXPECT_GT(a.x() * b.y() - a.y() * b.x(), 0);
  }
}

TEST(Repair, SplitsNonManifoldVertexIntoFans) {
  std::vector<Triangle> cones = test::tetrahedron().triangles;
  TriangleMesh m = test::tetrahedron();
  for (int v = 1; v < 4; ++v) m.positions.push_back(m.positions[v] + Vec3(0, 0, 3));
  for (Triangle t : test::tetrahedron().triangles) {
    for (int& v : t) v = v == 0 ? 0 : v + 3;
    m.triangles.push_back(t);
  }
  ASSERT_EQ(validate_mesh(m).nonmanifold_vertices, std::vector<int>{0});
  const RepairResult r = repair_mesh(m);
  EXPECT_EQ(r.split_vertices, 1);
  EXPECT_EQ(r.added_vertices, 1);
  EXPECT_TRUE(r.remaining.empty()) << r.remaining[0];
  const SurfaceMesh sm(r.mesh);
  const auto topo = sm.component_topology();
  ASSERT_EQ(topo.size(), 2u);
  EXPECT_EQ(topo[0].genus, 0);
  EXPECT_EQ(topo[1].euler, 2);
}

TriangleMesh read_shared(const std::filesystem::path& dir, const char* name) {
  return read_mesh(dir / name).mesh;
}

TEST(ValidateShared, DefectCountsMatchIndexNotes) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  EXPECT_EQ(validate_mesh(read_shared(dir, "hourglass_ico.obj")).nonmanifold_vertices.size(), 1u);
  EXPECT_EQ(validate_mesh(read_shared(dir, "cow.obj")).nonmanifold_vertices.size(), 1u);
  EXPECT_EQ(validate_mesh(read_shared(dir, "triple_vierbein.obj")).nonmanifold_edges.size(), 20u);
  EXPECT_EQ(validate_mesh(read_shared(dir, "inverted_triangles.obj")).misoriented_edges.size(),
            23889u);
  EXPECT_EQ(validate_mesh(read_shared(dir, "all_degen.off")).degenerate_faces.size() +
                validate_mesh(read_shared(dir, "all_degen.off")).repeated_vertex_faces.size(),
            7u);
  const ValidationReport broken = validate_mesh(read_shared(dir, "bunny_broken.ply"));
  EXPECT_EQ(broken.duplicate_faces.size(), 87u);
  EXPECT_EQ(broken.unreferenced_vertices.size(), 25u);
  EXPECT_EQ(validate_mesh(read_shared(dir, "stanford-bunny.obj")).unreferenced_vertices.size(),
            1113u);
  EXPECT_EQ(validate_mesh(read_shared(dir, "lettera.off")).unreferenced_vertices.size(), 3u);
  const ValidationReport moebius = validate_mesh(read_shared(dir, "moebius.obj"));
  EXPECT_FALSE(moebius.orientable);
  EXPECT_EQ(moebius.misoriented_edges.size(), 4u);
  for (const char* clean : {"torus.obj", "face.obj", "double-torus.obj", "beetle.obj"})
    EXPECT_TRUE(validate_mesh(read_shared(dir, clean)).is_oriented_manifold()) << clean;
  // The front ends' manifold_mesh: the full validation's verdict and message on each of them.
  for (const char* file : {"hourglass_ico.obj", "cow.obj", "triple_vierbein.obj",
                           "inverted_triangles.obj", "all_degen.off", "bunny_broken.ply",
                           "moebius.obj", "torus.obj", "face.obj", "beetle.obj"}) {
    const TriangleMesh m = read_shared(dir, file);
    std::string full = "accepted", fast = "accepted";
    try {
      require_manifold(validate_mesh(m), "ricci map");
    } catch (const TopologyError& e) {
      full = e.what();
    }
    try {
      manifold_mesh(m, "ricci map");
    } catch (const TopologyError& e) {
      fast = e.what();
    }
    EXPECT_EQ(fast, full) << file;
  }
}

TEST(RepairShared, FixableMeshesBecomeOrientedManifolds) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  struct Case {
    const char* file;
    int genus, boundaries;
  };
  for (const Case& c : {Case{"inverted_triangles.obj", 0, 6}, Case{"hourglass_ico.obj", 0, 0},
                        Case{"cow.obj", 0, 0}, Case{"stanford-bunny.obj", 0, 5}}) {
    SCOPED_TRACE(c.file);
    const RepairResult r = repair_mesh(read_shared(dir, c.file));
    EXPECT_TRUE(r.remaining.empty()) << (r.remaining.empty() ? "" : r.remaining[0]);
    const SurfaceMesh sm(r.mesh);
    for (const ComponentTopology& t : sm.component_topology()) {
      EXPECT_EQ(t.genus, c.genus);
    }
    EXPECT_EQ(sm.num_boundary_loops(), c.boundaries);
  }
  // Welding the duplicated seam of the cut fertility closes it back into genus 4; --no-weld
  // keeps the disk.
  const TriangleMesh cut = read_shared(dir, "fertility_cut.obj");
  const SurfaceMesh welded(repair_mesh(cut).mesh);
  EXPECT_EQ(welded.component_topology()[0].genus, 4);
  EXPECT_EQ(welded.num_boundary_loops(), 0);
  RepairOptions keep;
  keep.weld_duplicates = false;
  const RepairResult unwelded = repair_mesh(cut, keep);
  EXPECT_EQ(unwelded.welded_vertices, 0);
  EXPECT_EQ(SurfaceMesh(unwelded.mesh).num_boundary_loops(), 1);
  // Non-manifold edges have no unambiguous fix: they remain, and are named.
  const RepairResult vierbein = repair_mesh(read_shared(dir, "triple_vierbein.obj"));
  ASSERT_FALSE(vierbein.remaining.empty());
  EXPECT_NE(vierbein.remaining[0].find("non-manifold edges"), std::string::npos);
}

}  // namespace
}  // namespace ricci
