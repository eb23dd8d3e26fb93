#include "ricci/mesh/topology_summary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <functional>

#include "edge_table.hpp"

namespace ricci {

TopologySummary summarize_topology(const TriangleMesh& mesh) {
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  const auto& F = mesh.triangles;
  TopologySummary s;
  s.vertices = nv;
  s.faces = nf;

  const detail::EdgeTable table = detail::build_edge_table(nv, F);
  s.edges = table.num_edges();

  detail::UnionFind uf(nv);
  std::vector<char> referenced(static_cast<std::size_t>(nv), 0);
  std::vector<int> proper_faces;
  for (int f = 0; f < nf; ++f) {
    if (!detail::face_is_proper(F[f], nv)) continue;
    proper_faces.push_back(f);
    for (int v : F[f]) referenced[v] = 1;
    uf.unite(F[f][0], F[f][1]);
    uf.unite(F[f][1], F[f][2]);
  }
  std::vector<int> comp_of_root(static_cast<std::size_t>(nv), -1);
  for (int f : proper_faces) {
    int& c = comp_of_root[uf.find(F[f][0])];
    if (c < 0) c = s.components++;
  }
  auto comp = [&](int v) { return comp_of_root[uf.find(v)]; };
  s.per_component.resize(static_cast<std::size_t>(s.components));
  for (int v = 0; v < nv; ++v) {
    if (!referenced[v]) continue;
    ++s.referenced_vertices;
    ++s.per_component[comp(v)].vertices;
  }
  for (int f : proper_faces) ++s.per_component[comp(F[f][0])].faces;
  for (const auto& e : table.edges) ++s.per_component[comp(e[0])].edges;

  // Boundary loops: components of the graph of edges with exactly one face.
  detail::UnionFind boundary_uf(nv);
  std::vector<int> boundary_edges;
  for (int e = 0; e < table.num_edges(); ++e) {
    if (table.num_sides(e) != 1) continue;
    boundary_edges.push_back(e);
    boundary_uf.unite(table.edges[e][0], table.edges[e][1]);
  }
  std::vector<int> loop_of_root(static_cast<std::size_t>(nv), -1);
  for (int e : boundary_edges) {
    int& loop = loop_of_root[boundary_uf.find(table.edges[e][0])];
    if (loop < 0) {
      loop = s.boundaries++;
      s.boundary_lengths.push_back(0);
      ++s.per_component[comp(table.edges[e][0])].boundaries;
    }
    ++s.boundary_lengths[loop];
  }
  std::sort(s.boundary_lengths.begin(), s.boundary_lengths.end(), std::greater<>());

  const detail::Orientation orientation = detail::orient_consistently(F, table);
  for (int f : proper_faces)
    if (!orientation.orientable[orientation.component[f]])
      s.per_component[comp(F[f][0])].orientable = false;

  for (ComponentSummary& c : s.per_component) {
    c.euler = c.vertices - c.edges + c.faces;
    s.euler += c.euler;
    const int deficit = 2 - c.euler - c.boundaries;
    if (c.orientable) {
      c.genus = deficit / 2.0;
      s.genus += c.genus;
    } else {
      c.crosscaps = deficit;
      s.orientable = false;
    }
  }
  return s;
}

std::string topology_name(int genus, int boundaries) {
  if (genus == 0) {
    switch (boundaries) {
      case 0:
        return "sphere";
      case 1:
        return "disk";
      case 2:
        return "annulus";
      default:
        return fmt::format("genus 0 with {} boundaries", boundaries);
    }
  }
  if (boundaries == 0) return genus == 1 ? "torus" : fmt::format("closed genus {} surface", genus);
  return fmt::format("genus {} with {} boundar{}", genus, boundaries,
                     boundaries == 1 ? "y" : "ies");
}

}  // namespace ricci

namespace ricci {

std::string describe_topology(const TopologySummary& s) {
  auto one = [](const ComponentSummary& c) {
    if (!c.orientable)
      return fmt::format("non-orientable ({} crosscap{})", c.crosscaps, c.crosscaps == 1 ? "" : "s");
    if (c.genus != static_cast<int>(c.genus))
      return fmt::format("genus {} by the formula (not a manifold)", c.genus);
    return topology_name(static_cast<int>(c.genus), c.boundaries);
  };
  if (s.per_component.empty()) return "empty";
  if (s.per_component.size() == 1) return one(s.per_component[0]);
  if (s.per_component.size() > 4) return fmt::format("{} components", s.per_component.size());
  std::string out = fmt::format("{} components:", s.per_component.size());
  for (std::size_t i = 0; i < s.per_component.size(); ++i)
    out += (i ? ", " : " ") + one(s.per_component[i]);
  return out;
}

}  // namespace ricci
