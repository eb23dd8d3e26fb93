// Small helpers the subcommands share: atomic text output, progress on stderr, the topology
// block of reports.
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "map_job.hpp"
#include "ricci/flow/ricci_flow.hpp"
#include "ricci/mesh/surface_mesh.hpp"

namespace ricci::cli {

// Writes `content` to a temporary file beside `path` and renames it into place; throws IOError
// naming the path (and leaves nothing behind) on failure.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

// True when progress lines should go to stderr: forced on or off, else when stderr is a terminal.
bool show_progress(bool force_on, bool quiet);

// A progress callback printing "LABEL: step N  max|Kbar-K| ...", or none when progress is off.
std::function<void(const FlowProgress&)> progress_printer(const char* label, bool force_on,
                                                          bool quiet);

using app::topology_json;

// The exit code and message of the exception being handled (call inside a catch block): 2 for
// malformed or invalid input, 3 for I/O and file-system failures and out of memory, 1 for other library errors
// and, marked internal, anything else.
struct Failure {
  int code = 1;
  std::string message;
  bool internal = false;
};
Failure classify_current_exception();

}  // namespace ricci::cli
