#!/usr/bin/env bash
# Installs every build and test dependency of tandemtune from Debian 12 packages. Idempotent: when
# everything is present it only checks (well under a second) and installs nothing.
# Usage: scripts/install-deps.sh [all|build|run]: everything (the default); what configuring and
# building need; what only runs of the tool and the tests need (figures, the external readers of the
# exports, the sanitizer build's compiler), which scripts/test.sh installs while the build compiles.
set -euo pipefail
set_name="${1:-all}"

build_packages=(
  g++ make cmake ninja-build    # toolchain (OpenMP comes with g++: libgomp)
  libeigen3-dev                 # linear algebra (fit/)
  libxsimd-dev                  # SIMD batches of runs (lib/)
  libnlopt-cxx-dev              # NLopt with its C++ API (optimize/)
  libceres-dev                  # Ceres Solver (fit/)
  libsundials-dev               # SUNDIALS CVODE (lib/)
  librandom123-dev              # counter-based random numbers for Monte Carlo (lib/)
  libsuitesparse-dev            # KLU, CVODE's sparse linear solver on the physical coupling (lib/)
  libyaml-cpp-dev               # scenario files
  nlohmann-json3-dev            # JSON summaries and models
  libcli11-dev                  # command-line parsing
  libfmt-dev                    # formatting
  libgtest-dev libgmock-dev     # tests
  libbenchmark-dev              # the Google Benchmark suite (bench/)
  python3-dev pybind11-dev      # the Python module (python/), built for Debian's /usr/bin/python3
  python3-numpy python3-pytest  # its arrays and its tests (configuring checks for both)
  openmpi-bin libopenmpi-dev    # MPI-distributed sweeps (optional at build time)
  doxygen                       # the C++ API reference (the api_docs target)
)
run_packages=(
  python3-matplotlib            # figures (scripts/plot.py, run by Debian's /usr/bin/python3)
  fuzzylite                     # the fuzzylite command line, to check the exported .fis and .fll
  octave octave-fuzzy-logic-toolkit  # Octave reads the exported .fis in a test
  octave-control                # and checks the loop margins and frequency responses (its allmargin)
  clang libclang-rt-14-dev libomp-14-dev  # the sanitizer build and the libFuzzer harnesses
  lld-14                        # their linker: a third of GNU ld's time on sanitized executables
)
case "$set_name" in
  all) packages=("${build_packages[@]}" "${run_packages[@]}") ;;
  build) packages=("${build_packages[@]}") ;;
  run) packages=("${run_packages[@]}") ;;
  *) echo "install-deps.sh: the set must be all, build or run (got '$set_name')" >&2; exit 2 ;;
esac

missing=()
for p in "${packages[@]}"; do
  if [ "$(dpkg-query -W -f='${db:Status-Abbrev}' "$p" 2>/dev/null)" != "ii " ]; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install-deps: installing ${missing[*]}" >&2
sudo=()
[ "$(id -u)" -eq 0 ] || sudo=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
