// Exit statuses of the jampack executable: one table (also in README.md, "Exit statuses"), so
// scripts can rely on them. Each typed error of core/errors.hpp has its own status.
#pragma once
#include <stdexcept>

namespace jampack::app {

inline constexpr int exit_ok = 0;
inline constexpr int exit_input_error = 2;      // InputError: malformed or impossible input file or case
inline constexpr int exit_numerical_error = 3;  // NumericalError: accuracy not reachable, blow-up
inline constexpr int exit_resource_error = 4;   // ResourceError: would not fit in memory, disk full
inline constexpr int exit_check_failed = 5;     // CheckFailed: a fast kernel disagrees with its reference
inline constexpr int exit_output_error = 6;     // OutputError: an output cannot be created or written
inline constexpr int exit_usage = 64;           // UsageError or CLI11: malformed command line (EX_USAGE)
inline constexpr int exit_internal_error = 70;  // anything else (a bug: please report it)
// Ended by SIGINT, SIGTERM or SIGHUP: the temporaries are removed and the process ends by the
// signal, which a shell reports as 128 + its number (130, 143, 129).

// A command line jampack cannot act on: an unknown subcommand or option, a missing value, a value
// of the wrong kind or out of its range. The message names the option and the accepted values.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace jampack::app
