#!/usr/bin/env bash
# The test suite built with clang, AddressSanitizer and UndefinedBehaviorSanitizer, in
# ${TANDEMTUNE_SANITIZE_BUILD_DIR:-build-asan}, without MPI. The same build holds the libFuzzer
# harnesses (scripts/fuzz.sh runs them), so that the libraries are compiled once for both.
# Any report fails the test that triggered it. `--build-only` configures and builds, nothing more.
# lld links it (package lld-14): its links take less than half of GNU ld's time.
# Each library is compiled as a unity build (its sources in a few translation units): a fifth less
# of this build's time, and the sources must not clash when put together, which this build checks.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${TANDEMTUNE_SANITIZE_BUILD_DIR:-$root/build-asan}"
"$root/scripts/install-deps.sh"
# A folder configured with another compiler (g++, before this build was clang's) or generator (Make,
# before it was Ninja, as scripts/build.sh's) starts afresh.
if [ -f "$build/CMakeCache.txt" ] && { ! grep -q '^CMAKE_CXX_COMPILER:[A-Z]*=.*clang++' "$build/CMakeCache.txt" ||
                                       ! grep -qx 'CMAKE_GENERATOR:INTERNAL=Ninja' "$build/CMakeCache.txt"; }; then
  rm -rf "$build/CMakeCache.txt" "$build/CMakeFiles"
fi
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS=-O1 \
  -DCMAKE_EXE_LINKER_FLAGS=-fuse-ld=lld -DCMAKE_SHARED_LINKER_FLAGS=-fuse-ld=lld \
  -DTANDEMTUNE_SANITIZE=ON -DTANDEMTUNE_FUZZ=ON -DTANDEMTUNE_BUILD_BENCHMARKS=OFF \
  -DTANDEMTUNE_MPI=OFF -DCMAKE_UNITY_BUILD=ON >/dev/null
cmake --build "$build" -j "$(nproc)"
[ "${1:-}" = "--build-only" ] && exit 0
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:halt_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# The tests listed in tests/release_only.txt run in the Release suite only; the file says, group by
# group, where under the sanitizers the code they reach still runs.
patterns="$(grep -v -e '^#' -e '^$' "$root/tests/release_only.txt")"
while IFS= read -r pattern; do  # a line that names no test any more is an error, not a no-op
  if ! ctest --test-dir "$build" -N -R "^($pattern)\$" | grep -q '^Total Tests: [1-9]'; then
    echo "sanitize.sh: tests/release_only.txt: no test is named '$pattern'" >&2
    exit 2
  fi
done <<< "$patterns"
release_only="$(paste -sd '|' <<< "$patterns")"
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" -E "^($release_only)\$"
