#!/usr/bin/env bash
# Fuzzes every reader (fuzz/targets.hpp) with libFuzzer for a set time each (issue 28;
# docs/fuzzing.md). Usage: scripts/fuzz.sh BUILD_DIR SECONDS_PER_TARGET [TARGET...]
#   - builds the library and fuzz/ with clang-14, AddressSanitizer and UBSan in BUILD_DIR;
#   - writes the seed corpora with our own phantom and writer code (skelnav-fuzz-seeds);
#   - runs each target from its seeds, fuzz/regressions and its corpus of earlier runs
#     (BUILD_DIR/corpus/TARGET, kept), with a 10 s timeout per input and a 2 GB allocation cap;
#   - prints, per target, the inputs run, the coverage and the findings (BUILD_DIR/findings/).
# FUZZ_RUNS=N stops a target after N inputs (or SECONDS, whichever comes first), FUZZ_SEED=S
# fixes libFuzzer's random seed, FUZZ_FRESH=1 starts from the seeds alone (no corpus of
# earlier runs): with all three, a run tries a prefix of the same inputs on any machine, so
# CI (.ci/run) tries no input that a longer local run with the same settings did not.
# Exit 1 when any target found something: copy the input into fuzz/regressions/TARGET/,
# fix the reader, and `make test` replays it from then on.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:?usage: scripts/fuzz.sh BUILD_DIR SECONDS [TARGET...]}
SECONDS_EACH=${2:?usage: scripts/fuzz.sh BUILD_DIR SECONDS [TARGET...]}
shift 2
JOBS=${JOBS:-$(nproc)}

CC=clang-14 CXX=clang++-14 cmake -S . -B "$BUILD" -DSKELNAV_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DSKELNAV_BUILD_TESTS=OFF -DSKELNAV_BUILD_BENCH=OFF -DSKELNAV_BUILD_VIEWER=OFF >/dev/null
cmake --build "$BUILD" -j "$JOBS" --target fuzz-all

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=($(sed -n 's/^set(SKELNAV_FUZZ_TARGETS \(.*\))$/\1/p' fuzz/CMakeLists.txt))
fi

SEEDS="$BUILD/seeds"
rm -rf "$SEEDS"
"$BUILD/bin/skelnav-fuzz-seeds" "$SEEDS" "${SKELNAV_SHARED_DATA:-../shared/data}" >/dev/null

# ITK keeps singletons to the end of the process: not leaks of ours.
export ASAN_OPTIONS=detect_leaks=0:allocator_may_return_null=0
export UBSAN_OPTIONS=print_stacktrace=1
found=0
printf '%-18s %10s %8s %8s %s\n' target inputs cov corpus findings
for t in "${targets[@]}"; do
  corpus="$BUILD/corpus/$t" findings="$BUILD/findings/$t"
  rm -rf "$findings"  # (this run's findings only)
  mkdir -p "$corpus" "$findings" "$SEEDS/$t"
  log="$BUILD/findings/$t.log"
  dirs=("$corpus" "$SEEDS/$t")
  [ -d "fuzz/regressions/$t" ] && dirs+=("fuzz/regressions/$t")
  status=0
  limit=(-max_total_time="$SECONDS_EACH")
  [ -n "${FUZZ_RUNS:-}" ] && limit+=(-runs="$FUZZ_RUNS")
  [ -n "${FUZZ_FRESH:-}" ] && rm -rf "$corpus" && mkdir -p "$corpus"
  [ -n "${FUZZ_SEED:-}" ] && limit+=(-seed="$FUZZ_SEED")
  "$BUILD/bin/fuzz-$t" "${limit[@]}" -timeout=10 -rss_limit_mb=2560 -malloc_limit_mb=2048 \
    -artifact_prefix="$findings/" -print_final_stats=1 "${dirs[@]}" >"$log" 2>&1 || status=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1 || true)
  cov=$( (grep -o 'cov: [0-9]*' "$log" || true) | tail -1 | cut -d' ' -f2)
  n=$(find "$findings" -type f | wc -l)
  printf '%-18s %10s %8s %8s %s\n' "$t" "${runs:-?}" "${cov:-?}" "$(ls "$corpus" | wc -l)" \
    "$([ "$n" -gt 0 ] || [ "$status" -ne 0 ] && echo "$n in $findings (log $log)" || echo none)"
  if [ "$n" -gt 0 ] || [ "$status" -ne 0 ]; then found=1; fi
done
exit $found
