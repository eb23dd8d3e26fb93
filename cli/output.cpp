#include "output.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <new>

#include "ricci/error.hpp"
#include "ricci/mesh/io.hpp"

namespace ricci::cli {

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  write_file_atomically(path, content);
}

bool show_progress(bool force_on, bool quiet) {
  if (quiet) return false;
  return force_on || ::isatty(STDERR_FILENO);
}

std::function<void(const FlowProgress&)> progress_printer(const char* label, bool force_on,
                                                          bool quiet) {
  if (!show_progress(force_on, quiet)) return {};
  return [label](const FlowProgress& p) {
    fmt::print(stderr, "{}{}: step {:3d}  max|Kbar-K| {:.3e}  step length {:.3g}  flips {}\n", label,
               p.phase.empty() ? std::string() : " (" + p.phase + ")", p.iteration, p.max_error,
               p.step, p.flips);
  };
}


Failure classify_current_exception() {
  try {
    throw;
  } catch (const FormatError& e) {
    return {2, e.what()};
  } catch (const IOError& e) {
    return {3, e.what()};
  } catch (const InvalidInput& e) {
    return {2, e.what()};
  } catch (const Error& e) {
    return {1, e.what()};
  } catch (const std::bad_alloc&) {
    return {3, "out of memory"};
  } catch (const std::filesystem::filesystem_error& e) {
    return {3, e.what()};
  } catch (const std::exception& e) {
    return {1, e.what(), true};
  } catch (...) {
    return {1, "unknown exception", true};
  }
}

}  // namespace ricci::cli
