#!/usr/bin/env bash
# Fuzzes jampack's readers with libFuzzer under ASan + UBSan (RELIABILITY.md, "Fuzzing").
#
#   tools/fuzz.sh READER SECONDS [SOURCE_DIR]
#     READER      dump | data | xyz | h5md | case | all (all: each reader SECONDS in turn)
#     SECONDS     wall time of each run (libFuzzer -max_total_time)
#     SOURCE_DIR  the jampack tree to build (default: the repository this script is in; e.g. a
#                 snapshot of the committed tree: git archive HEAD | tar -x -C DIR)
#
# Builds tests/fuzz/ with clang-14 into build-fuzz/ of the repository (gitignored), writes the
# seed corpora (build-fuzz/seeds/READER, by make_seeds from the repository's inputs) and runs
# build-fuzz/fuzz_READER on the growing corpus build-fuzz/corpus/READER plus the seeds and the
# known reproducers (tests/data/fuzz_regressions/READER-*). Crashes, leaks, timeouts and OOMs are
# written to build-fuzz/artifacts/READER/ (crash-*, leak-*, timeout-*, oom-*). The log is
# build-fuzz/logs/READER-DATE.log; the last lines (executions, exec/s, cov, ft) are printed.
#
# Environment: FUZZ_BUILD=0 skips the (re)build when build-fuzz/ has binaries; FUZZ_JOBS=N runs
# N libFuzzer processes (-fork=N, which goes on past crashes, leaks, OOMs and timeouts, each still
# written to artifacts/; default: one process that stops at its first finding); FUZZ_ARGS adds
# libFuzzer flags (e.g. FUZZ_ARGS=-only_ascii=1); FUZZ_REGRESSIONS=0 leaves the known reproducers
# out of the corpus (one that still crashes stops the run at its start: a regression check).
# Everything runs under nice -n 19, builds with -j2.
set -euo pipefail

usage() { echo "usage: $0 dump|data|xyz|h5md|case|all SECONDS [SOURCE_DIR]" >&2; exit 2; }
[[ $# -ge 2 && $# -le 3 ]] || usage
reader=$1
seconds=$2
[[ $seconds =~ ^[0-9]+$ ]] || usage
repo=$(cd "$(dirname "$0")/.." && pwd)
source_dir=$(cd "${3:-$repo}" && pwd)
build=$repo/build-fuzz
case $reader in
  dump|data|xyz|h5md|case) readers=("$reader") ;;
  all) readers=(dump data xyz h5md case) ;;
  *) usage ;;
esac

if [[ ${FUZZ_BUILD:-1} == 0 && -x $build/make_seeds ]]; then
  :  # FUZZ_BUILD=0: fuzz the binaries as built (the sources may have changed since)
elif ! [[ -f $build/build.ninja || -f $build/Makefile ]] || \
   [[ $(cat "$build/.source_dir" 2>/dev/null) != "$source_dir" ]]; then
  rm -rf "$build"
  generator=()
  command -v ninja >/dev/null && generator=(-G Ninja)
  CC=clang-14 CXX=clang++-14 nice -n 19 cmake -S "$source_dir/tests/fuzz" -B "$build" \
    "${generator[@]}" >/dev/null
  echo "$source_dir" > "$build/.source_dir"
  nice -n 19 cmake --build "$build" -j2
else
  nice -n 19 cmake --build "$build" -j2
fi
rm -rf "$build/seeds"
nice -n 19 "$build/make_seeds" "$source_dir" "$build/seeds"

# Leaks (libFuzzer runs LeakSanitizer after an input that mallocs more than it frees) and UBSan
# reports are findings like crashes.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
export HDF5_USE_FILE_LOCKING=FALSE

status=0
for r in "${readers[@]}"; do
  corpus=$build/corpus/$r
  artifacts=$build/artifacts/$r
  mkdir -p "$corpus" "$artifacts" "$build/logs"
  dict=()
  [[ -f $source_dir/tests/fuzz/$r.dict ]] && dict=(-dict="$source_dir/tests/fuzz/$r.dict")
  regressions=$(mktemp -d)
  [[ ${FUZZ_REGRESSIONS:-1} == 1 ]] && cp "$source_dir"/tests/data/fuzz_regressions/"$r"-* "$regressions"/ 2>/dev/null || true
  # HDF5 1.10 computes negative sizes from corrupt files (e.g. a local heap's, H5HL_protect ->
  # H5MM_realloc(-136)) and handles the NULL that realloc then returns as an error; ASan would abort
  # on the request instead. Let it return NULL, as glibc does, for the H5MD harness.
  # (tests/data/fuzz_regressions/h5md-hdf5-local-heap-negative-realloc; RELIABILITY.md.)
  asan_options=$ASAN_OPTIONS
  [[ $r == h5md && $asan_options != *allocator_may_return_null* ]] && \
    asan_options=$asan_options:allocator_may_return_null=1
  lsan_options=${LSAN_OPTIONS:-}
  [[ $r == h5md && -z $lsan_options ]] && lsan_options=suppressions=$source_dir/tests/fuzz/h5md.lsan.supp
  log=$build/logs/$r-$(date -u +%Y%m%dT%H%M%SZ).log
  fork=()
  [[ -n ${FUZZ_JOBS:-} ]] && fork=(-fork="$FUZZ_JOBS" -ignore_crashes=1 -ignore_ooms=1 -ignore_timeouts=1)
  echo "== fuzz_$r for ${seconds} s (log: $log)"
  set +e
  # shellcheck disable=SC2086
  ASAN_OPTIONS=$asan_options LSAN_OPTIONS=$lsan_options nice -n 19 "$build/fuzz_$r" "$corpus" "$build/seeds/$r" "$regressions" "${dict[@]}" "${fork[@]}" \
    -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=10 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$artifacts/" ${FUZZ_ARGS:-} >"$log" 2>&1
  rc=$?
  set -e
  rm -rf "$regressions"
  grep -E '^#[0-9]+(.*(INITED|DONE|pulse|NEW|REDUCE)|: cov:)' "$log" | tail -n 3 || true
  grep -E '^stat::' "$log" || true
  if [[ $rc -ne 0 ]]; then
    status=1
    echo "fuzz_$r stopped with status $rc: a finding. Its report:"
    grep -E -m 12 'ERROR: |SUMMARY: |terminate called|what\(\):|runtime error:|^    #[0-9] |Test unit written' "$log" || tail -n 40 "$log"
  fi
  ls "$artifacts" | sed 's/^/  artifact: /' || true
done
exit $status
