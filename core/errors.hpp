// Typed errors of jampack. The command line maps each to an exit status (see app/exit_codes.hpp);
// the message is one sentence that names the file, the place in it and what was expected.
#pragma once
#include <stdexcept>
#include <string>

namespace jampack {

// Malformed or impossible input: a file, a field of a case, a command-line value.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A computation that cannot meet its stated accuracy or has left the physical regime
// (NaN, tolerance below the achievable floor, a blown-up trajectory).
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A request that would not fit the machine (memory), with a suggestion in the message.
class ResourceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace jampack
