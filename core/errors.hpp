// Typed errors of jampack. The command line maps each to an exit status (app/exit_codes.hpp, the
// table in README.md); the message is one sentence that names the file, the place in it and what
// was expected.
#pragma once
#include <stdexcept>
#include <string>

namespace jampack {

// Malformed or impossible input: a file, a field of a case, a command-line value.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Parameters of an analysis that cannot act on this input (e.g. a q_max below the box's shortest
// reciprocal vector): an InputError the command line reports as a usage error.
class ParameterError : public InputError {
 public:
  using InputError::InputError;
};

// A computation that cannot meet its stated accuracy or has left the physical regime
// (NaN, tolerance below the achievable floor, a blown-up trajectory).
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A request that would not fit the machine: memory (with a suggestion in the message), or a disk
// that filled up (or a file-size limit) while an output was written.
class ResourceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A fast kernel disagreed with its reference twin beyond the stated tolerance (a `compare` gate,
// or the gate a command runs before it uses the fast kernel).
class CheckFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An output could not be created or written for a reason other than space: a missing or
// read-only directory, a path that is a directory, a failed rename.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The error for a write of `name` that failed with errno `error`: ResourceError when the disk is
// full, a quota or a file-size limit is reached (ENOSPC, EDQUOT, EFBIG), OutputError otherwise.
// `what` says which operation failed ("writing", "closing", ...).
[[noreturn]] void throw_write_error(const std::string& name, int error, const std::string& what);

}  // namespace jampack
