// Every mesh in ../shared/meshes against the topology measured independently in its INDEX.tsv:
// V, F (as stored), components, boundary loops, genus per component, non-manifold edges. For the
// oriented manifolds the halfedge structure must agree with the orientation-free count.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "ricci/error.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/surface_mesh.hpp"
#include "ricci/mesh/topology_summary.hpp"
#include "ricci/mesh/validate.hpp"
#include "test_paths.hpp"

namespace ricci {
namespace {

struct IndexRow {
  std::string file, genus;
  int vertices = 0, faces = 0, components = 0, boundaries = 0, nonmanifold_edges = 0;
};

std::vector<IndexRow> read_index(const std::filesystem::path& dir) {
  std::ifstream in(dir / "INDEX.tsv");
  std::string line;
  std::getline(in, line);  // header
  std::vector<IndexRow> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> cols;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, '\t');) cols.push_back(c);
    if (cols.size() < 10) continue;
    IndexRow r;
    r.file = cols[0];
    r.vertices = std::stoi(cols[4]);
    r.faces = std::stoi(cols[5]);
    r.components = std::stoi(cols[6]);
    r.boundaries = std::stoi(cols[7]);
    r.genus = cols[8];
    r.nonmanifold_edges = std::stoi(cols[9]);
    rows.push_back(r);
  }
  return rows;
}

TEST(SharedMeshes, TopologyEqualsIndex) {
  RICCI_REQUIRE_SHARED_MESHES(dir);
  const auto rows = read_index(dir);
  ASSERT_GE(rows.size(), 40u);
  int oriented_manifolds = 0;
  for (const IndexRow& row : rows) {
    SCOPED_TRACE(row.file);
    const ReadResult file = read_mesh(dir / row.file);
    const TopologySummary t = summarize_topology(file.mesh);
    const ValidationReport v = validate_mesh(file.mesh);
    EXPECT_EQ(file.mesh.num_vertices(), row.vertices);
    EXPECT_EQ(static_cast<int>(file.input_faces), row.faces);
    EXPECT_EQ(t.components, row.components);
    EXPECT_EQ(t.boundaries, row.boundaries);
    EXPECT_EQ(static_cast<int>(v.nonmanifold_edges.size()), row.nonmanifold_edges);
    if (row.genus.starts_with("N")) {
      ASSERT_EQ(t.per_component.size(), 1u);
      EXPECT_FALSE(t.per_component[0].orientable);
      EXPECT_EQ(t.per_component[0].crosscaps, std::stoi(row.genus.substr(1)));
    } else {
      // Comma-separated genus per component, possibly cut short with "...".
      std::stringstream ss(row.genus);
      std::size_t i = 0;
      for (std::string g; std::getline(ss, g, ','); ++i) {
        if (g == "...") break;
        ASSERT_LT(i, t.per_component.size());
        EXPECT_TRUE(t.per_component[i].orientable);
        EXPECT_DOUBLE_EQ(t.per_component[i].genus, std::stod(g)) << "component " << i;
      }
    }
    if (v.invalid_faces.empty() && v.repeated_vertex_faces.empty() && v.nonmanifold_edges.empty() &&
        v.nonmanifold_vertices.empty() && v.misoriented_edges.empty()) {
      ++oriented_manifolds;
      const SurfaceMesh m(file.mesh);
      EXPECT_EQ(m.num_edges(), t.edges);
      EXPECT_EQ(m.num_boundary_loops(), t.boundaries);
      EXPECT_EQ(m.euler_characteristic(), t.euler);
      const auto comps = m.component_topology();
      ASSERT_EQ(comps.size(), t.per_component.size());
      for (std::size_t c = 0; c < comps.size(); ++c) {
        EXPECT_EQ(comps[c].vertices, t.per_component[c].vertices);
        EXPECT_EQ(comps[c].faces, t.per_component[c].faces);
        EXPECT_EQ(comps[c].boundaries, t.per_component[c].boundaries);
        EXPECT_EQ(comps[c].genus, t.per_component[c].genus);
      }
    } else {
      EXPECT_THROW(SurfaceMesh{file.mesh}, TopologyError);
    }
  }
  EXPECT_GE(oriented_manifolds, 28);
}

}  // namespace
}  // namespace ricci
