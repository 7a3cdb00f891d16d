#!/usr/bin/env bash
# The whole test suite built with AddressSanitizer and UndefinedBehaviorSanitizer, in
# ${TANDEMTUNE_SANITIZE_BUILD_DIR:-build-asan}, without MPI (so CI also builds and tests that way).
# Any report fails the test that triggered it.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${TANDEMTUNE_SANITIZE_BUILD_DIR:-$root/build-asan}"
"$root/scripts/install-deps.sh"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS=-O1 -DTANDEMTUNE_SANITIZE=ON \
  -DTANDEMTUNE_BUILD_BENCHMARKS=OFF -DTANDEMTUNE_MPI=OFF >/dev/null
cmake --build "$build" -j "$(nproc)"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:halt_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# The end-to-end tests that take longest under the sanitizers run in the Release suite only: whole
# runs with figures (smaller runs of run, validate and tune-schedule stay here), the study, the two
# benchmarks, the installed-package build (no sanitized code), the physical calibration (the paper
# coupling's stay here) and the safety suite again in a deep TMPDIR. Together they took half of this
# suite's time; what only they reach here is the study, the benchmarks and the report's what-to-fly
# comparison.
long='^(deep_tmpdir\.safety_test|Calibrate\.WorksOnThePhysicalCouplingAndWithDisturbancesOnAFixedSeed'
long+='|Cli\.(TheDefaultSchedulePassesAndTheMassesOutsideItsDomainAreNotCounted'
long+='|TheReportSaysWhatToFlyAgainstTheNominalTuningAndTheArticlesLaw|TheReportsRecipesReproduceTheRunsBytes'
long+='|BenchReportsThroughputAndTheFastPathsAccuracy|TheFittedScheduleFliesNearTheOptimumAtEveryValidationMass'
long+='|TheInstalledPackageWorksFromASeparateProject|TheArticleIsComparedOnlyWithTheArticlesScenario'
long+='|TheStudyRunsEveryLawAndGripAndComparesThemInOneTable'
long+='|ThePhysicalBenchReportsEveryIntegratorAgainstTheTightReference))$'
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" -E "$long"
