// `ricci map` as a function, for the command itself and for `ricci batch`.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace ricci::cli {

struct MapArgs {
  std::string mesh, to = "auto", corners, out, domain_out, report, disk_method = "punctured",
      cones, svg, png;
  int center = -1, boundary_vertex = -1, outer = -1, max_iter = 100, copies = 0, checks = 16;
  double tol = 1e-10;
  bool no_flips = false, progress = false, quiet = false;
  bool silent = false;  // nothing on stdout or stderr (batch runs)
};

// Maps one mesh and writes the requested outputs (none when the map fails). Returns the exit code
// (0 converged, 1 not converged or not clean); the report, when report_out is given, even without
// --report. Library errors propagate as exceptions (bad input, I/O).
int run_map(const MapArgs& args, nlohmann::json* report_out = nullptr);

}  // namespace ricci::cli
