#!/usr/bin/env bash
# Installs dependencies, builds relief (Release) and runs the whole test suite with ctest; then the
# same suite again in an AddressSanitizer + UndefinedBehaviorSanitizer build (build-asan/).
# Last, every libFuzzer target runs for RELIEF_FUZZ_SECONDS (default 60) with the project's seed
# corpus (fuzz/run). RELIEF_SKIP_SANITIZE=1 skips the sanitizer pass, RELIEF_FUZZ_SECONDS=0 the fuzzing.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs="$(nproc)"
# ccache (a Debian package, installed above) when present: a rebuild of an unchanged file, also in
# a fresh clone elsewhere on the same machine, comes from the cache. Paths are hashed relative to
# the clone, so clones in different folders share it.
cmake_launcher=()
if command -v ccache >/dev/null 2>&1; then
  cmake_launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1 RELIEF_FUZZ_LAUNCHER=ccache
fi

echo "== release build and tests"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DRELIEF_REQUIRE_PYTHON=ON "${cmake_launcher[@]}" >/dev/null
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs" --timeout 300

if [ "${RELIEF_SKIP_SANITIZE:-0}" != "1" ]; then
  echo "== sanitizer build (ASan + UBSan) and tests"
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRELIEF_SANITIZE=ON -DRELIEF_BUILD_BENCH=OFF \
    "${cmake_launcher[@]}" >/dev/null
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
