#!/usr/bin/env bash
# The main job on the embedded default scenario: build, then simulate the article's run
# (mP = 5 kg, P_Z = 200 rpm/N) and print its metrics. Extra arguments go to `tandemtune simulate`.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${TANDEMTUNE_BUILD_DIR:-$root/build}"
"$root/scripts/build.sh" >/dev/null
exec "$build/apps/tandemtune" simulate "$@"
