// ricci: command-line front end of the Ricci library. Parses, calls the library, writes files and
// maps outcomes to exit codes: 0 success, 1 tolerance not reached, 2 bad usage or invalid input,
// 3 I/O failure.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <new>
#include <vector>

#include "blas_threads.hpp"
#include "commands.hpp"
#include "huge_pages.hpp"
#include "output.hpp"
#include "ricci/error.hpp"
#include "ricci/linalg/sparse_cholesky.hpp"

int main(int argc, char** argv) {
  ricci::app::reexec_with_huge_pages(argv, true);  // once, before anything is allocated
  ricci::app::single_threaded_blas();
  ricci::SparseCholesky::pretouch_large_blocks(true);  // see sparse_cholesky.hpp
  CLI::App app{"ricci: computational conformal geometry on triangle meshes (discrete Ricci flow)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "ricci 0.1.0");
  std::vector<std::pair<CLI::App*, ricci::cli::Action>> commands;
  auto add = [&](ricci::cli::Action (*make)(CLI::App&), const char* name, const char* help) {
    CLI::App* sub = app.add_subcommand(name, help);
    commands.emplace_back(sub, make(*sub));
  };
  add(ricci::cli::add_info, "info", "Print the topology and defects of a mesh");
  add(ricci::cli::add_repair, "repair",
      "Fix the defects with an unambiguous fix and write the result");
  add(ricci::cli::add_flow, "flow", "Discrete Ricci flow to prescribed curvature (Newton)");
  add(ricci::cli::add_map, "map", "Conformal map onto a canonical domain (any topology; --to auto picks it)");
  add(ricci::cli::add_batch, "batch",
      "Map every mesh of a folder, past failures, with a summary.csv");
  add(ricci::cli::add_view, "view",
      "Write a self-contained HTML page showing a map: surface and domain side by side");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }

  try {
    for (auto& [sub, action] : commands)
      if (sub->parsed()) return action();
    return 2;
  } catch (...) {
    const ricci::cli::Failure f = ricci::cli::classify_current_exception();
    fmt::print(stderr, "ricci: {}{}\n", f.code == 1 && f.internal ? "internal error (please report): " : "error: ", f.message);
    return f.code;
  }
}
