#!/usr/bin/env bash
# The whole test suite: install, configure, build, the C++ API reference (docs/api, warnings as
# errors), then every GoogleTest suite through CTest; then the
# suite built with clang, AddressSanitizer and UndefinedBehaviorSanitizer (scripts/sanitize.sh); then
# each libFuzzer harness of that build for ${TANDEMTUNE_FUZZ_SECONDS:-10} s (scripts/fuzz.sh).
# TANDEMTUNE_QUICK=1 runs only the first part.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${TANDEMTUNE_BUILD_DIR:-$root/build}"
# The build's packages first; then what only the tests run, installed while the build compiles
# (build.sh's own check finds its set present and leaves apt, busy with the other, alone).
"$root/scripts/install-deps.sh" build
"$root/scripts/install-deps.sh" run &
run_deps=$!
TANDEMTUNE_DEPS=build "$root/scripts/build.sh"
wait "$run_deps"
echo "== the C++ API reference (Doxygen; a warning fails it)"
cmake --build "$build" --target api_docs
ctest --test-dir "$build" --output-on-failure -j "$(nproc)"
if [ "${TANDEMTUNE_QUICK:-0}" != "1" ]; then
  echo "== the test suite under AddressSanitizer and UndefinedBehaviorSanitizer"
  "$root/scripts/sanitize.sh"
  echo "== fuzzing"
  "$root/scripts/fuzz.sh" "${TANDEMTUNE_FUZZ_SECONDS:-10}"
fi
