#!/usr/bin/env bash
# The main job on the embedded default scenario: build, then the whole pipeline
# (`tandemtune run`: sweep, table, fit, export, validate, figures, report) into out/paper.
# Extra arguments go to `tandemtune run`.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${TANDEMTUNE_BUILD_DIR:-$root/build}"
"$root/scripts/build.sh" >/dev/null
cd "$root"
exec "$build/apps/tandemtune" run "$@"
