#!/usr/bin/env bash
# Runs each libFuzzer harness for a bounded time on a copy of the seed corpus in tests/fuzz_corpus/.
# The harnesses are built by scripts/sanitize.sh (clang, ASan + UBSan, coverage), in its build
# folder ${TANDEMTUNE_SANITIZE_BUILD_DIR:-build-asan}; after it, nothing is rebuilt.
# Usage: scripts/fuzz.sh [seconds per harness, default 60]
# A failing input is saved as build-asan/<harness>-crash-* and fails the script; reproduce it with
#   build-asan/fuzz/fuzz_<harness> build-asan/<harness>-crash-<hash>
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${TANDEMTUNE_SANITIZE_BUILD_DIR:-$root/build-asan}"
seconds="${1:-60}"
"$root/scripts/sanitize.sh" --build-only >/dev/null
# One harness per core at a time (libFuzzer runs one process): each still gets its full time.
harnesses=(scenario table model checkpoint calibrate_target frontend ulog)
parallel="$(nproc)"
fuzz_one() {
  local harness=$1 corpus="$build/corpus/$1"
  mkdir -p "$corpus"
  cp -n "$root/tests/fuzz_corpus/$harness/"* "$corpus/" 2>/dev/null || true
  "$build/fuzz/fuzz_$harness" -max_total_time="$seconds" -max_len=8192 -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$build/$harness-" "$corpus" > "$build/$harness.log" 2>&1
}
declare -A rc
for ((i = 0; i < ${#harnesses[@]}; i += parallel)); do
  declare -A pid=()
  for harness in "${harnesses[@]:i:parallel}"; do
    fuzz_one "$harness" &
    pid[$harness]=$!
  done
  for harness in "${!pid[@]}"; do
    set +e
    wait "${pid[$harness]}"
    rc[$harness]=$?
    set -e
  done
done
failed=0
for harness in "${harnesses[@]}"; do
  runs=$(grep -Eo 'stat::number_of_executed_units: [0-9]+' "$build/$harness.log" | grep -Eo '[0-9]+$' || echo "?")
  if [ "${rc[$harness]}" -ne 0 ]; then
    echo "fuzz: $harness FAILED after $runs inputs (exit ${rc[$harness]}); see $build/$harness.log"
    grep -E "ERROR|SUMMARY|Test unit written" "$build/$harness.log" | head -5
    failed=1
  else
    echo "fuzz: $harness: $runs inputs in ${seconds} s, no failure"
  fi
done
exit $failed
