#!/usr/bin/env bash
# Sets up, builds and passes every test: the full suite in the optimised build, then the core and hw
# tests again under AddressSanitizer + UndefinedBehaviorSanitizer and under ThreadSanitizer (the engine's
# threads hammer its queues and mailbox there), the libFuzzer targets for a bounded time, and the
# SocketCAN tests on a real kernel with vcan inside qemu (the guest's clock is qemu's instruction
# counter, so a loaded host cannot make its real-time trials fail), and the release preset builds.
# The dev tests include the lab store tests (label labstore), against a throwaway PostgreSQL cluster
# started in a fresh temp dir (scripts/pg-test-cluster.sh) and stopped when this script exits, however.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup-deps.sh

echo "== build (dev preset)"
cmake --preset dev >/dev/null
cmake --build --preset dev

echo "== throwaway PostgreSQL cluster for the lab store tests (scripts/pg-test-cluster.sh)"
pg_dir=$(mktemp -d /tmp/rrf-pg.XXXXXX)
stop_pg() {
  bash scripts/pg-test-cluster.sh stop "$pg_dir" || true
  rm -rf "$pg_dir"
}
trap stop_pg EXIT
trap 'exit 1' INT TERM HUP  # so that the EXIT trap runs on these too
pg_env=$(bash scripts/pg-test-cluster.sh start "$pg_dir")
eval "$pg_env"
export RRF_TEST_OCTAVE_REQUIRED=1  # setup-deps installed Octave: the MAT export is loaded with it

echo "== tests (dev preset)"
ctest --preset dev

echo "== core and hw tests under ASan + UBSan (asan preset)"
cmake --preset asan >/dev/null
cmake --build --preset asan --target rrf_core_tests rrf_hw_tests
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --preset asan -L 'core|hw'

echo "== core and hw tests under ThreadSanitizer (tsan preset)"
cmake --preset tsan >/dev/null
cmake --build --preset tsan --target rrf_core_tests rrf_hw_tests
TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 ctest --preset tsan -L 'core|hw'

echo "== release build (release preset: -O3, no -Werror, as a distribution builds it)"
cmake --preset release >/dev/null
cmake --build --preset release

echo "== fuzz targets, about 20 s each (fuzz preset)"
bash tests/fuzz/run-fuzzers.sh 20

echo "== SocketCAN on a real kernel with vcan, in qemu (scripts/vcan-qemu)"
RRF_VCAN_EXTRA_BINARIES="build/dev/app/rrf-simdrive/rrf-simdrive build/dev/app/rrf-trial app/rrf-simdrive/vcan-smoke.sh" \
  bash scripts/vcan-qemu/run.sh build/dev

echo "== Debian package: build, dpkg -i, run the installed programs (scripts/package-test.sh)"
bash scripts/package-test.sh
