// Ricci's exception hierarchy. Every library error derives from ricci::Error, so a caller can
// catch one type; the CLI maps the classes to exit codes (InvalidInput/TopologyError -> 2,
// IOError -> 3). Messages name the function or file, the defect and the element indices.
// A computation that merely did not converge is a status in its Result, never an exception.
#pragma once

#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>

namespace ricci {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The caller passed something the algorithm's preconditions exclude (bad options, bad targets).
class InvalidInput : public Error {
 public:
  using Error::Error;
};

// The mesh is not what the algorithm needs: non-manifold, wrong topology, degenerate faces.
class TopologyError : public InvalidInput {
 public:
  using InvalidInput::InvalidInput;
};

// A linear solver failed in a way no status can describe (e.g. out of memory in factorization).
class SolverError : public Error {
 public:
  using Error::Error;
};

// A file could not be read or written, or its content is malformed. Names the file and the line
// or byte offset.
class IOError : public Error {
 public:
  using Error::Error;
};

// The file was read but its content is malformed, or it is not a mesh file at all (unknown
// extension, not a regular file): bad input rather than a failing system, so the CLI exits 2.
class FormatError : public IOError {
 public:
  using IOError::IOError;
};

// "3, 17, 42 (and 5 more)": at most `max_shown` indices, for error messages.
std::string format_indices(std::span<const int> indices, std::size_t max_shown = 10);

}  // namespace ricci
