// Exit statuses of the jampack executable (one place, so scripts can rely on them).
#pragma once
#include <stdexcept>

namespace jampack::app {

inline constexpr int exit_ok = 0;
inline constexpr int exit_usage = 105;        // CLI11's own code for a malformed command line
inline constexpr int exit_input_error = 2;    // malformed or impossible input
inline constexpr int exit_numerical_error = 3;
inline constexpr int exit_resource_error = 4; // would not fit in memory
inline constexpr int exit_check_failed = 5;   // `jampack compare`: fast and reference disagree
inline constexpr int exit_internal_error = 70;

// Thrown by `jampack compare` when the gate fails.
class CheckFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace jampack::app
