#include <fmt/format.h>

#include "commands.hpp"
#include "ricci/error.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/mesh/repair.hpp"
#include "ricci/mesh/topology_summary.hpp"

namespace ricci::cli {

Action add_repair(CLI::App& app) {
  struct Args {
    std::string in, out;
    bool no_weld = false, ascii = false;
  };
  auto a = std::make_shared<Args>();
  app.add_option("IN", a->in, "Input mesh")->required();
  app.add_option("OUT", a->out, "Output mesh (.obj .off .ply)")->required();
  app.add_flag("--no-weld", a->no_weld,
               "Keep vertices at identical positions apart (meshes cut open on purpose)");
  app.add_flag("--ascii", a->ascii, "Write PLY as ASCII instead of binary");
  return [a]() {
    writable_format(a->out);
    const ReadResult file = read_mesh(a->in);
    RepairOptions options;
    options.weld_duplicates = !a->no_weld;
    const RepairResult r = repair_mesh(file.mesh, options);
    if (r.mesh.triangles.empty())
      throw InvalidInput(
          fmt::format("repair: no faces left in {} after removing the defective "
                      "ones; nothing written",
                      a->in));
    WriteOptions w;
    w.binary = !a->ascii;
    write_mesh(a->out, r.mesh, w);
    fmt::print("{}: {} vertices, {} faces -> {}: {} vertices, {} faces\n", a->in,
               file.mesh.num_vertices(), file.mesh.num_faces(), a->out, r.mesh.num_vertices(),
               r.mesh.num_faces());
    const std::string before = describe_topology(summarize_topology(file.mesh));
    const std::string after = describe_topology(summarize_topology(r.mesh));
    if (before == after)
      fmt::print("  topology: {}\n", after);
    else
      fmt::print("  topology changed: {} -> {}{}\n", before, after,
                 r.welded_vertices > 0 ? " (welding joined vertices at equal positions; --no-weld "
                                         "keeps them apart)"
                                       : "");
    if (r.changes.empty()) fmt::print("  nothing to change\n");
    for (const std::string& line : r.changes) fmt::print("  {}\n", line);
    for (const std::string& line : r.remaining)
      fmt::print("  left (no unambiguous fix): {}\n", line);
    return 0;
  };
}

}  // namespace ricci::cli
