#!/usr/bin/env bash
# Builds the fuzz preset and runs every fuzz_* target for a bounded time on its seed corpus
# (tests/fuzz/corpus/<target>/). New inputs go to a scratch corpus under build/fuzz/, never into the seeds.
# Fails if a target crashes, leaks, trips a sanitizer, or a target has no seed folder.
#
#   tests/fuzz/run-fuzzers.sh [SECONDS_PER_TARGET]      (default 20)
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-20}

command -v clang++ >/dev/null || { echo "fuzz: clang++ is missing (apt-get install clang libclang-rt-14-dev)" >&2; exit 1; }
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz

shopt -s nullglob
targets=(build/fuzz/fuzzers/fuzz_*)
[ ${#targets[@]} -gt 0 ] || { echo "fuzz: no fuzz_* targets were built" >&2; exit 1; }
for bin in "${targets[@]}"; do
  name=$(basename "$bin")
  seeds="tests/fuzz/corpus/$name"
  [ -d "$seeds" ] || { echo "fuzz: $name has no seed corpus folder $seeds" >&2; exit 1; }
  work="build/fuzz/corpus-work/$name"
  mkdir -p "$work"
  echo "fuzz: $name for ${seconds} s ($(ls "$seeds" | wc -l) seeds)"
  log="build/fuzz/$name.log"
  if ! ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="build/fuzz/$name-" "$work" "$seeds" >"$log" 2>&1; then
    tail -60 "$log"
    echo "fuzz: $name FAILED (crash input under build/fuzz/$name-*)" >&2
    exit 1
  fi
  runs=$(grep -m1 -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  rate=$(grep -o 'exec/s: [0-9]*' "$log" | tail -1 || true)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
  echo "fuzz: $name passed: $runs runs, $rate, $cov"
done
