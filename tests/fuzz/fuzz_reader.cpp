// libFuzzer harness for jampack's input readers (RELIABILITY.md, "Fuzzing").
//
// One source, one reader per executable, chosen at compile time:
//   JAMPACK_FUZZ_DUMP  LAMMPS text dump   io::read_snapshot(path, Format::lammps_dump, options)
//   JAMPACK_FUZZ_DATA  LAMMPS data file   io::read_snapshot(path, Format::lammps_data, options)
//   JAMPACK_FUZZ_XYZ   extended XYZ       io::read_snapshot(path, Format::xyz, options)
//   JAMPACK_FUZZ_H5MD  H5MD (HDF5)        io::read_snapshot(path, Format::h5md, options)
//   JAMPACK_FUZZ_CASE  case TOML          read_scene(path)
// read_snapshot is called rather than the format's reader because it also runs the validation
// (Particles::validate) that every caller gets.
//
// Input layout of the snapshot harnesses: byte 0 is a flag byte, the rest is the file.
//   bit 0        gzip-compress the file with zlib before writing it (text formats only): the text
//                reader inflates gzip files that it recognises by their magic bytes
//   bit 1        ReadOptions::positions_only
//   bits 2-3     ReadOptions::frame: 0 -> -1 (last), 1 -> 0, 2 -> 1, 3 -> -2 (data files: always -1)
// The case harness takes the whole input as the TOML file.
//
// The file is written to /dev/shm/jampack_fuzz_<reader>_<pid> (one per process, reused, removed at
// exit). Expected failures are jampack's typed errors (core/errors.hpp): InputError, NumericalError,
// ResourceError. Nothing else is caught: a std::bad_alloc, std::length_error, std::out_of_range or
// any other exception escaping a reader terminates the process (libstdc++ prints its type and
// what()), and libFuzzer records the input as a crash.
#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "core/errors.hpp"
#if defined(JAMPACK_FUZZ_CASE)
#include "core/contact_params.hpp"
#else
#include "core/io/snapshot_io.hpp"
#endif

namespace {

#if defined(JAMPACK_FUZZ_DUMP)
constexpr const char* kName = "dump";
constexpr jampack::io::Format kFormat = jampack::io::Format::lammps_dump;
constexpr bool kText = true;
#elif defined(JAMPACK_FUZZ_DATA)
constexpr const char* kName = "data";
constexpr jampack::io::Format kFormat = jampack::io::Format::lammps_data;
constexpr bool kText = true;
#elif defined(JAMPACK_FUZZ_XYZ)
constexpr const char* kName = "xyz";
constexpr jampack::io::Format kFormat = jampack::io::Format::xyz;
constexpr bool kText = true;
#elif defined(JAMPACK_FUZZ_H5MD)
constexpr const char* kName = "h5md";
constexpr jampack::io::Format kFormat = jampack::io::Format::h5md;
constexpr bool kText = false;
#elif defined(JAMPACK_FUZZ_CASE)
constexpr const char* kName = "case";
#else
#error "define one of JAMPACK_FUZZ_DUMP, _DATA, _XYZ, _H5MD, _CASE"
#endif

const std::string& input_path() {
  static const std::string path = [] {
    std::string p = "/dev/shm/jampack_fuzz_" + std::string(kName) + "_" + std::to_string(::getpid());
#if defined(JAMPACK_FUZZ_CASE)
    p += ".toml";
#endif
    std::atexit([] { std::remove(input_path().c_str()); });
    return p;
  }();
  return path;
}

// JAMPACK_FUZZ_VERBOSE=1 prints the message of each expected error (for looking at a corpus).
void expected(const std::exception& e) {
  static const bool verbose = std::getenv("JAMPACK_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "expected error: %s\n", e.what());
}

void die(const char* what) {
  std::perror(what);
  std::abort();
}

void write_plain(const std::string& path, const uint8_t* data, size_t size) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  if (fd < 0) die("fuzz harness: open");
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n <= 0) die("fuzz harness: write");
    done += static_cast<size_t>(n);
  }
  ::close(fd);
}

[[maybe_unused]] void write_gzip(const std::string& path, const uint8_t* data, size_t size) {
  gzFile f = gzopen(path.c_str(), "wb1");
  if (!f) die("fuzz harness: gzopen");
  if (size > 0 && gzwrite(f, data, static_cast<unsigned>(size)) != static_cast<int>(size))
    die("fuzz harness: gzwrite");
  if (gzclose(f) != Z_OK) die("fuzz harness: gzclose");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = input_path();
#if defined(JAMPACK_FUZZ_CASE)
  write_plain(path, data, size);
  try {
    const jampack::Scene scene = jampack::read_scene(path);
    volatile double sink = scene.dt;
    (void)sink;
  } catch (const jampack::InputError& e) {
    expected(e);
  } catch (const jampack::NumericalError& e) {
    expected(e);
  } catch (const jampack::ResourceError& e) {
    expected(e);
  }
#else
  if (size == 0) return 0;
  const uint8_t flags = data[0];
  ++data;
  --size;
  if (kText && (flags & 1))
    write_gzip(path, data, size);
  else
    write_plain(path, data, size);
  jampack::io::ReadOptions options;
  options.positions_only = (flags & 2) != 0;
  options.h5md_in_process = true;  // HDF5 itself under the sanitizers, not a forked child
  static constexpr long kFrames[4] = {-1, 0, 1, -2};
  options.frame = kFormat == jampack::io::Format::lammps_data ? -1 : kFrames[(flags >> 2) & 3];
  try {
    const jampack::Snapshot s = jampack::io::read_snapshot(path, kFormat, options);
    volatile std::size_t sink = s.particles.size();
    (void)sink;
  } catch (const jampack::InputError& e) {
    expected(e);
  } catch (const jampack::NumericalError& e) {
    expected(e);
  } catch (const jampack::ResourceError& e) {
    expected(e);
  }
#endif
  return 0;
}
