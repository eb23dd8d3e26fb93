#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/topology_summary.hpp"
#include "ricci/mesh/validate.hpp"

namespace ricci::cli {
namespace {

nlohmann::json pairs_json(const std::vector<std::array<int, 2>>& pairs) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& p : pairs) out.push_back({p[0], p[1]});
  return out;
}

// A whole genus prints as an integer, a fractional one (non-manifold input) as a number.
nlohmann::json genus_json(double g) {
  if (g == static_cast<double>(static_cast<long long>(g))) return static_cast<long long>(g);
  return g;
}

nlohmann::json info_json(const ReadResult& file, const TopologySummary& t,
                         const ValidationReport& r) {
  nlohmann::json j;
  j["vertices"] = t.vertices;
  j["faces"] = t.faces;
  j["edges"] = t.edges;
  j["components"] = t.components;
  j["boundaries"] = t.boundaries;
  // Non-orientable: no genus (crosscaps instead). A fractional genus flags a non-manifold input,
  // as in ../shared/meshes/INDEX.tsv.
  int crosscaps = 0;
  for (const ComponentSummary& c : t.per_component) crosscaps += c.crosscaps;
  j["genus"] = t.orientable ? genus_json(t.genus) : nlohmann::json(nullptr);
  if (!t.orientable) j["crosscaps"] = crosscaps;
  j["euler"] = t.euler;
  j["nonmanifold_edges"] = r.nonmanifold_edges.size();
  j["nonmanifold_vertices"] = r.nonmanifold_vertices.size();
  j["degenerate_faces"] = r.degenerate_faces.size();
  j["duplicate_vertices"] = r.duplicate_vertices.size();
  // Beyond the contract:
  j["format"] = to_string(file.format);
  j["input_faces"] = file.input_faces;
  j["notes"] = file.notes;
  j["referenced_vertices"] = t.referenced_vertices;
  j["unreferenced_vertices"] = r.unreferenced_vertices.size();
  j["repeated_vertex_faces"] = r.repeated_vertex_faces.size();
  j["duplicate_faces"] = r.duplicate_faces.size();
  j["misoriented_edges"] = r.misoriented_edges.size();
  j["orientable"] = t.orientable;
  j["manifold"] = r.is_manifold();
  j["oriented_manifold"] = r.is_oriented_manifold();
  j["boundary_lengths"] = t.boundary_lengths;
  nlohmann::json comps = nlohmann::json::array();
  for (const ComponentSummary& c : t.per_component) {
    nlohmann::json jc = {{"vertices", c.vertices}, {"edges", c.edges},
                         {"faces", c.faces},       {"boundaries", c.boundaries},
                         {"euler", c.euler},       {"orientable", c.orientable}};
    if (c.orientable)
      jc["genus"] = genus_json(c.genus);
    else
      jc["crosscaps"] = c.crosscaps;
    comps.push_back(jc);
  }
  j["per_component"] = comps;
  nlohmann::json defects;
  defects["nonmanifold_edges"] = pairs_json(r.nonmanifold_edges);
  defects["misoriented_edges"] = pairs_json(r.misoriented_edges);
  defects["nonmanifold_vertices"] = r.nonmanifold_vertices;
  defects["degenerate_faces"] = r.degenerate_faces;
  defects["repeated_vertex_faces"] = r.repeated_vertex_faces;
  defects["duplicate_faces"] = r.duplicate_faces;
  defects["duplicate_vertices"] = r.duplicate_vertices;
  defects["unreferenced_vertices"] = r.unreferenced_vertices;
  j["defect_elements"] = defects;
  return j;
}

std::string plural(long long n, std::string_view one, std::string_view many) {
  return fmt::format("{} {}", n, n == 1 ? one : many);
}

void print_text(const std::string& path, const ReadResult& file, const TopologySummary& t,
                const ValidationReport& r) {
  fmt::print("{}: {} file, {}, {}, {}\n", path, to_string(file.format),
             plural(t.vertices, "vertex", "vertices"), plural(t.faces, "face", "faces"),
             plural(t.edges, "edge", "edges"));
  for (const std::string& note : file.notes) fmt::print("  note: {}\n", note);
  fmt::print("topology: {}, {}, Euler characteristic {}\n",
             plural(t.components, "component", "components"),
             plural(t.boundaries, "boundary loop", "boundary loops"), t.euler);
  const std::size_t shown = std::min<std::size_t>(t.per_component.size(), 10);
  for (std::size_t i = 0; i < shown; ++i) {
    const ComponentSummary& c = t.per_component[i];
    std::string kind;
    if (!c.orientable)
      kind = fmt::format("non-orientable, {}", plural(c.crosscaps, "crosscap", "crosscaps"));
    else if (!r.is_manifold() || c.genus != static_cast<int>(c.genus))
      kind = fmt::format("genus {} by the formula (not a manifold)", c.genus);
    else
      kind = topology_name(static_cast<int>(c.genus), c.boundaries);
    fmt::print("  component {}: {}, {}, {}, chi {}: {}\n", i,
               plural(c.vertices, "vertex", "vertices"), plural(c.faces, "face", "faces"),
               plural(c.boundaries, "boundary", "boundaries"), c.euler, kind);
  }
  if (t.per_component.size() > shown)
    fmt::print("  ... and {} more components\n", t.per_component.size() - shown);
  const auto defects = r.describe();
  if (defects.empty()) {
    fmt::print("defects: none (an oriented manifold)\n");
    return;
  }
  fmt::print("defects{}:\n",
             r.is_oriented_manifold() ? " (harmless: the mesh is an oriented manifold)" : "");
  for (const std::string& line : defects) fmt::print("  {}\n", line);
  if (!r.is_oriented_manifold())
    fmt::print(
        "algorithms that need an oriented manifold will refuse this mesh; try `ricci repair`\n");
}

}  // namespace

Action add_info(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  app.add_option("MESH", *path, "Mesh file (.obj .off .ply .stl)")->required();
  app.add_flag("--json", *json, "Print one JSON object (keys: DESIGN.md section 6)");
  return [path, json]() {
    const ReadResult file = read_mesh(*path);
    const TopologySummary t = summarize_topology(file.mesh);
    const ValidationReport r = validate_mesh(file.mesh);
    if (*json)
      fmt::print("{}\n", info_json(file, t, r).dump(2));
    else
      print_text(*path, file, t, r);
    return 0;
  };
}

}  // namespace ricci::cli
