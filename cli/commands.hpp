// The `ricci` subcommands. Each registers its options on the app and returns the action to run
// once parsing succeeded; the action returns the exit code (DESIGN.md section 6). Library
// exceptions propagate to main, which maps them to exit codes in one place.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>

namespace ricci::cli {

using Action = std::function<int()>;

Action add_info(CLI::App& app);
Action add_repair(CLI::App& app);
Action add_flow(CLI::App& app);
Action add_map(CLI::App& app);
Action add_batch(CLI::App& app);
Action add_view(CLI::App& app);

}  // namespace ricci::cli
