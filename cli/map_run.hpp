// `ricci map` as a function, for the command itself and for `ricci batch`.
#pragma once

#include <nlohmann/json.hpp>

#include "map_job.hpp"

namespace ricci::cli {

using app::MapArgs;

// Reads args.mesh, maps it (app::compute_map) and writes the requested outputs (none but the
// report when the map fails). Returns the exit code (0 converged and clean, 1 otherwise); the
// report, when report_out is given, even without --report. Library errors propagate as
// exceptions (bad input, I/O).
int run_map(const MapArgs& args, nlohmann::json* report_out = nullptr);

}  // namespace ricci::cli
