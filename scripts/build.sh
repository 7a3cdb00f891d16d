#!/usr/bin/env bash
# Installs the dependencies, configures and builds tandemtune (Release) in ${TANDEMTUNE_BUILD_DIR:-build}.
# TANDEMTUNE_DEPS=build installs only what the build needs (scripts/install-deps.sh).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${TANDEMTUNE_BUILD_DIR:-$root/build}"
"$root/scripts/install-deps.sh" "${TANDEMTUNE_DEPS:-all}"
# Ninja compiles a target's files while the libraries it links are still compiling. A folder that
# another generator configured (Make, before this script chose Ninja) starts afresh.
if [ -f "$build/CMakeCache.txt" ] && ! grep -qx 'CMAKE_GENERATOR:INTERNAL=Ninja' "$build/CMakeCache.txt"; then
  rm -rf "$build/CMakeCache.txt" "$build/CMakeFiles"
fi
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE="${TANDEMTUNE_BUILD_TYPE:-Release}" "$@" >/dev/null
cmake --build "$build" -j "$(nproc)"
