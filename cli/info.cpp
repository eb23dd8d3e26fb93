#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "map_job.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/topology_summary.hpp"
#include "ricci/mesh/validate.hpp"

namespace ricci::cli {
namespace {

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
    if (*json) {
      nlohmann::json j = app::info_json(t, r);
      j["format"] = to_string(file.format);
      j["input_faces"] = file.input_faces;
      j["notes"] = file.notes;
      fmt::print("{}\n", j.dump(2));
    } else {
      print_text(*path, file, t, r);
    }
    return 0;
  };
}

}  // namespace ricci::cli
