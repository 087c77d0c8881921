// Frames of trajectory files: where they start, and which one ReadOptions::frame names.
#pragma once
#include <cstddef>
#include <fmt/format.h>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "core/io/text_reader.hpp"

namespace jampack::io {

// The 0-based index of frame `requested` (negative counts from the end, -1 is the last) among
// `count` frames. Throws InputError "WHERE: frame K requested, but there are N frames (0..N-1)".
inline std::size_t frame_index(long requested, std::size_t count, const std::string& where) {
  const long n = static_cast<long>(count);
  const long index = requested >= 0 ? requested : n + requested;
  if (index < 0 || index >= n)
    throw InputError(fmt::format("{}: frame {} requested, but there {} {} frame{}{}", where,
                                 requested, n == 1 ? "is" : "are", n, n == 1 ? "" : "s",
                                 n > 0 ? fmt::format(" (0..{})", n - 1) : ""));
  return static_cast<std::size_t>(index);
}

// Where each frame of a text file starts. `skip_frame(lines, k)` passes over frame k (reading its
// header, skipping its particle lines) and returns false at the end of the text. The scan stops
// after frame `requested` if that is >= 0, and runs to the end otherwise.
template <typename SkipFrame>
std::vector<LineCursor::Mark> frame_starts(LineCursor& lines, long requested,
                                           SkipFrame skip_frame) {
  std::vector<LineCursor::Mark> starts;
  for (;;) {
    const LineCursor::Mark start = lines.mark();
    if (!skip_frame(lines, starts.size())) break;
    starts.push_back(start);
    if (requested >= 0 && starts.size() > static_cast<std::size_t>(requested)) break;
  }
  return starts;
}

}  // namespace jampack::io
