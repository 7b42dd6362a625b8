#!/usr/bin/env bash
# Installs dependencies, builds relief (Release) and runs the whole test suite with ctest, and the
# Slurm test (tests/slurm/slurm_test.sh, about 15 s); then the same suite again in an
# AddressSanitizer + UndefinedBehaviorSanitizer build (build-asan/).
# Last, every libFuzzer target runs for RELIEF_FUZZ_SECONDS (default 60) with the project's seed
# corpus (fuzz/run). RELIEF_SKIP_SANITIZE=1 skips the sanitizer pass, RELIEF_FUZZ_SECONDS=0 the fuzzing.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs="$(nproc)"

echo "== release build and tests"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs" --timeout 300

echo "== a frame rendered in 4 parts on a single-node Slurm, merged, against a local render"
bash tests/slurm/slurm_test.sh build

if [ "${RELIEF_SKIP_SANITIZE:-0}" != "1" ]; then
  echo "== sanitizer build (ASan + UBSan) and tests"
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRELIEF_SANITIZE=ON >/dev/null
  cmake --build build-asan -j"$jobs"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j"$jobs" --timeout 600
fi

fuzz_seconds="${RELIEF_FUZZ_SECONDS:-60}"
if [ "$fuzz_seconds" != "0" ]; then
  echo "== fuzzing every reader for ${fuzz_seconds}s each (fuzz/run)"
  # Fixed seed and at most 200000 executions per target (about 60 s here): CI replays the same
  # inputs every time, so a red run means a change broke a reader, not that the dice were new.
  RELIEF_FUZZ_RUNS="${RELIEF_FUZZ_RUNS:-200000}" bash fuzz/run all "$fuzz_seconds"
fi
