// Validators for command-line values (CLI11), so that a value outside its range is refused with
// its option named instead of being saturated or replaced by a default:
//   ->check(integer_in(1, 1 << 20))   the whole string an integer within [lo, hi]
//   ->check(positive_number)          a finite number > 0
//   ->check(non_negative_number)      a finite number >= 0
// An option that is not given keeps its default; a given value must pass.
#pragma once
#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <limits>
#include <string>
#include <vector>

#include "app/exit_codes.hpp"
#include "core/errors.hpp"
#include "core/io/text_reader.hpp"

namespace jampack::app {

inline CLI::Validator integer_in(std::int64_t lo, std::int64_t hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        std::int64_t v = 0;
        const char* first = s.data() + (s.size() > 1 && s[0] == '+' ? 1 : 0);
        const auto [ptr, ec] = std::from_chars(first, s.data() + s.size(), v);
        if (ec == std::errc::result_out_of_range || (ec == std::errc() && ptr == s.data() + s.size() && (v < lo || v > hi)))
          return fmt::format("value {} is out of range; expected an integer in [{}, {}]", s, lo, hi);
        if (ec != std::errc() || ptr != s.data() + s.size())
          return fmt::format("value '{}' is not an integer; expected an integer in [{}, {}]", s, lo, hi);
        return {};
      },
      fmt::format("INT in [{}, {}]", lo, hi));
}

namespace detail {
inline std::string number_check(const std::string& s, bool allow_zero) {
  double v = 0;
  if (!io::parse_double(s, v) || !std::isfinite(v) || !(allow_zero ? v >= 0 : v > 0))
    return fmt::format("value '{}': expected a finite number {} 0", s, allow_zero ? ">=" : ">");
  return {};
}
}  // namespace detail

inline const CLI::Validator positive_number(
    [](std::string& s) { return detail::number_check(s, false); }, "NUMBER > 0");
inline const CLI::Validator non_negative_number(
    [](std::string& s) { return detail::number_check(s, true); }, "NUMBER >= 0");

// Most threads a command accepts (a larger count is a typo, not a machine).
inline constexpr std::int64_t max_threads = 4096;

// "LO:HI" (two finite numbers, LO < HI) of a range option such as --slab Z0:Z1 or --q-range;
// UsageError naming the option and the expected form otherwise.
inline std::pair<double, double> parse_range(const std::string& s, const std::string& option, const std::string& form) {
  const auto colon = s.find(':');
  double lo = 0, hi = 0;
  if (colon == std::string::npos || !io::parse_double(s.substr(0, colon), lo) ||
      !io::parse_double(s.substr(colon + 1), hi) || !std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi))
    throw UsageError(fmt::format("{} '{}': expected {} (two numbers, the first smaller)", option, s, form));
  return {lo, hi};
}
inline std::pair<double, double> parse_slab(const std::string& s) { return parse_range(s, "--slab", "Z0:Z1"); }

// --frame K | all: a frame index (0-based; negative from the end) or every frame of the input.
struct FrameChoice {
  long index = -1;
  bool all = false;
};
inline CLI::Option* add_frame_option(CLI::App* app, FrameChoice& choice, const std::string& all_help) {
  return app
      ->add_option_function<std::string>(
          "--frame",
          [&choice](const std::string& v) {
            if (v == "all") {
              choice.all = true;
              return;
            }
            std::int64_t k = 0;
            if (!io::parse_int64(v, k))
              throw CLI::ValidationError(
                  fmt::format("--frame '{}': expected a frame index (0-based; negative from the end) or all", v));
            choice.index = static_cast<long>(k);
          },
          "frame index (0-based; negative from the end), or all: " + all_help)
      ->default_str("-1 (last)");
}

// The frames a command reads: the one chosen, or 0 .. F-1 for --frame all, F counted by
// `read_frame` of the last frame (Snapshot::frames_in_file); InputError naming `input` if the
// reader could not count them.
template <typename ReadFrame>
std::vector<long> frames_to_read(const FrameChoice& choice, const std::string& input, ReadFrame read_frame) {
  if (!choice.all) return {choice.index};
  const std::size_t count = read_frame(-1).frames_in_file;
  if (count == 0) throw InputError(fmt::format("{}: cannot count its frames", input));
  std::vector<long> frames;
  for (std::size_t k = 0; k < count; ++k) frames.push_back(static_cast<long>(k));
  return frames;
}

}  // namespace jampack::app
