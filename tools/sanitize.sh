#!/usr/bin/env bash
# Builds jampack with sanitizers and runs its tests (RELIABILITY.md, "Sanitizers").
#
#   tools/sanitize.sh [asan|tsan] [SOURCE_DIR]
#     asan (default)  GCC, -fsanitize=address,undefined, the whole project, every CTest suite
#     tsan            GCC -fsanitize=thread, linked against LLVM's libomp (libomp-14-dev: it
#                     implements GCC's GOMP_* entry points) instead of libgomp, with LLVM's
#                     Archer tool (OMPT) telling TSan about OpenMP's synchronisation; the suites
#                     that run OpenMP kernels (TSAN_TESTS below). (clang cannot compile
#                     fast/structure_factor.cpp: it uses GCC's __builtin_shuffle; and libgomp has
#                     no OMPT, so with it TSan reports libgomp's own hand-offs as races.)
#     SOURCE_DIR      the tree to build (default: the repository this script is in). To test the
#                     committed tree while the working tree is being edited:
#                       git -C REPO archive HEAD | tar -x -C /tmp/san-src && tools/sanitize.sh asan /tmp/san-src
#
# Build directories: build-asan/ and build-tsan/ of the repository (gitignored; BUILD_DIR= overrides).
# Builds run under nice -n 19 with -j2 (JOBS= overrides). Logs: BUILD/ctest.log. Each suite may take
# up to 3 h under ASan (test_compare_contacts takes ~1 h in one process on this machine).
set -euo pipefail

mode=${1:-asan}
repo=$(cd "$(dirname "$0")/.." && pwd)
source_dir=$(cd "${2:-$repo}" && pwd)
jobs=${JOBS:-2}
[[ $mode == asan || $mode == tsan ]] || { echo "usage: $0 [asan|tsan] [SOURCE_DIR]" >&2; exit 2; }
build=${BUILD_DIR:-$repo/build-$mode}
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)

# The flags are the whole story: a build type of our own ("Sanitize") keeps the Release flags
# (-O3, -march=native, the per-file vector-width options) out. NDEBUG as in Release, so the code
# runs as shipped (Eigen's and our asserts are not what is tested here).
common="-g -O1 -fno-omit-frame-pointer -DNDEBUG"
if [[ $mode == asan ]]; then
  cc=gcc; cxx=g++
  flags="$common -fsanitize=address,undefined"
  link="-fsanitize=address,undefined"
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
  export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$source_dir/tools/sanitize/lsan.supp:print_suppressions=1}
else
  cc=gcc; cxx=g++
  flags="$common -fsanitize=thread"
  link="-fsanitize=thread -Wl,--as-needed"
  libomp=/usr/lib/llvm-14/lib/libomp.so
  archer=/usr/lib/llvm-14/lib/libarcher.so
  [[ -f $archer && -f $libomp ]] || { echo "no $archer or $libomp (apt-get install libomp-14-dev)" >&2; exit 2; }
  # Archer makes libomp's synchronisation (barriers, reductions, tasks, locks) visible to TSan
  # through OMPT; without it TSan reports the runtime's own hand-offs as races.
  export OMP_TOOL_LIBRARIES=$archer
  export ARCHER_OPTIONS=${ARCHER_OPTIONS:-verbose=1}
  # FFTW (libfftw3_omp) and the other system libraries are not instrumented; tsan.supp: libomp's
  # internal mutex initialisation as seen by GCC's libtsan.
  export TSAN_OPTIONS=${TSAN_OPTIONS:-ignore_noninstrumented_modules=1:halt_on_error=0:second_deadlock_stack=1:suppressions=$source_dir/tools/sanitize/tsan.supp}
  export OMP_NUM_THREADS=${OMP_NUM_THREADS:-2}
fi

if [[ $(cat "$build/.source_dir" 2>/dev/null) != "$source_dir" ]]; then rm -rf "$build"; fi
mkdir -p "$build"
echo "$source_dir" > "$build/.source_dir"
cmake_args=(-S "$source_dir" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Sanitize
  -DJAMPACK_NATIVE=OFF -DCMAKE_C_COMPILER=$cc -DCMAKE_CXX_COMPILER=$cxx
  "-DCMAKE_C_FLAGS=$flags" "-DCMAKE_CXX_FLAGS=$flags"
  "-DCMAKE_EXE_LINKER_FLAGS=$link" "-DCMAKE_SHARED_LINKER_FLAGS=$link")
if [[ $mode == tsan ]]; then
  # GCC's -fopenmp for the pragmas, LLVM's libomp (ahead of the driver's -lgomp, which
  # --as-needed then drops) for the runtime.
  cmake_args+=("-DOpenMP_CXX_FLAGS=-fopenmp" -DOpenMP_CXX_LIB_NAMES=omp "-DOpenMP_omp_LIBRARY=$libomp"
    "-DCMAKE_BUILD_RPATH=$(dirname "$libomp")")
fi
nice -n 19 cmake "${cmake_args[@]}" >"$build/cmake.log"

if [[ $mode == asan ]]; then
  nice -n 19 cmake --build "$build" -j"$jobs"
  cd "$build"
  set +e
  nice -n 19 ctest --output-on-failure --timeout 10800 ${CTEST_ARGS:-} 2>&1 | tee ctest.log
  rc=${PIPESTATUS[0]}
else
  # The suites with OpenMP kernels (S(q) NUFFT and direct sums, contact lists and forces).
  TSAN_TESTS=${TSAN_TESTS:-test_structure_factor test_compare_sq test_compare_contacts test_contacts_reference}
  # shellcheck disable=SC2086
  nice -n 19 cmake --build "$build" -j"$jobs" --target $TSAN_TESTS
  cd "$build"
  set +e
  rc=0
  : > ctest.log
  for t in $TSAN_TESTS; do
    echo "== $t ${TSAN_RUN_TEST:+--run_test=$TSAN_RUN_TEST}" | tee -a ctest.log
    # shellcheck disable=SC2086
    nice -n 19 ./$t --log_level=test_suite ${TSAN_RUN_TEST:+--run_test=$TSAN_RUN_TEST} >>ctest.log 2>&1
    status=$?
    echo "$t: exit status $status" | tee -a ctest.log
    [[ $status -ne 0 ]] && rc=1
  done
  echo "ThreadSanitizer warnings in all: $(grep -c 'WARNING: ThreadSanitizer' ctest.log)" | tee -a ctest.log
  grep -q 'WARNING: ThreadSanitizer' ctest.log && rc=1
fi
exit $rc
