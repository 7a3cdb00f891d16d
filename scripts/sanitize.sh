#!/usr/bin/env bash
# The test suite built with clang, AddressSanitizer and UndefinedBehaviorSanitizer, in
# ${TANDEMTUNE_SANITIZE_BUILD_DIR:-build-asan}, without MPI. The same build holds the libFuzzer
# harnesses (scripts/fuzz.sh runs them), so that the libraries are compiled once for both.
# Any report fails the test that triggered it. `--build-only` configures and builds, nothing more.
# Each library is compiled as a unity build (its sources in a few translation units): a fifth less
# of this build's time, and the sources must not clash when put together, which this build checks.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${TANDEMTUNE_SANITIZE_BUILD_DIR:-$root/build-asan}"
"$root/scripts/install-deps.sh"
# A folder configured with another compiler (g++, before this build was clang's) starts afresh.
if [ -f "$build/CMakeCache.txt" ] && ! grep -q '^CMAKE_CXX_COMPILER:[A-Z]*=.*clang++' "$build/CMakeCache.txt"; then
  rm -rf "$build/CMakeCache.txt" "$build/CMakeFiles"
fi
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS=-O1 \
  -DTANDEMTUNE_SANITIZE=ON -DTANDEMTUNE_FUZZ=ON -DTANDEMTUNE_BUILD_BENCHMARKS=OFF \
  -DTANDEMTUNE_MPI=OFF -DCMAKE_UNITY_BUILD=ON >/dev/null
cmake --build "$build" -j "$(nproc)"
[ "${1:-}" = "--build-only" ] && exit 0
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:halt_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# The tests that take longest under the sanitizers run in the Release suite only: whole runs through
# the command with figures (the report's recipes, which rerun them; what runs find and report is
# checked here in process, by run_folder_test, and smaller runs of run, validate, table and
# tune-schedule stay here), the study, the two benchmarks, the installed-package build (no
# sanitized code), the physical calibration and the calibration of kF from a table (the other
# calibrations stay here), the safety suite again in a deep TMPDIR, the 300-point and retried-step
# comparisons with the reference integrator (the smaller verdict and divergence tests stay here),
# the acceptance of the default schedule on the full grid, the stable-argmin table of the realistic
# physical scenario (the tuning limits' unit tests stay here) and the generated controller's
# replay (its programs are compiled without the sanitizers anyway). What only they reach here is
# the study, the benchmarks and the report's what-to-fly comparison.
long='^(deep_tmpdir\.safety_test|Calibrate\.(WorksOnThePhysicalCouplingAndWithDisturbancesOnAFixedSeed'
long+='|RecoversTheThrustConstantFromAnAdaptationTable)'
long+='|Verdict\.TheDefaultPathsStatusIsTheReferencesAtThreeHundredPointsAcrossTheSchema'
long+='|Cli\.(TheDefaultSchedulePassesAndTheMassesOutsideItsDomainAreNotCounted'
long+='|TheReportSaysWhatToFlyAgainstTheNominalTuningAndTheArticlesLaw|TheReportsRecipesReproduceTheRunsBytes'
long+='|BenchReportsThroughputAndTheFastPathsAccuracy|TheFittedScheduleFliesNearTheOptimumAtEveryValidationMass'
long+='|TheInstalledPackageWorksFromASeparateProject'
long+='|TheStudyRunsEveryLawAndGripAndComparesThemInOneTable'
long+='|ThePhysicalBenchReportsEveryIntegratorAgainstTheTightReference'
long+='|AnUnstableFastPathIsRetriedAtSmallerStepsNotReportedAsDiverged'
long+='|ARunOfSeveralGainsIsReproducedByItsRecipes'
long+='|ATableNeverHandsOverAGainUnstableAtHoverAndIsThePlainArgminWhereAllAreStable)'
long+='|Controller\.TheGeneratedLawIsTheModelsDiscretisedExactlyInDoubleAndCloselyInFloat)$'
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" -E "$long"
