# Every third-party dependency comes from a Debian 12 package (scripts/install-deps.sh installs them).
# A missing one stops configuration with the name of the package that provides it.

macro(tandemtune_require pkg debian)
  find_package(${pkg} ${ARGN} QUIET)
  if(NOT ${pkg}_FOUND)
    message(FATAL_ERROR "tandemtune: ${pkg} not found; install the Debian package '${debian}' "
                        "(scripts/install-deps.sh installs every dependency)")
  endif()
endmacro()

tandemtune_require(Eigen3 libeigen3-dev 3.3 NO_MODULE)
tandemtune_require(SUNDIALS libsundials-dev 6.0 CONFIG)
tandemtune_require(yaml-cpp libyaml-cpp-dev CONFIG)
tandemtune_require(nlohmann_json nlohmann-json3-dev 3.2 CONFIG)
tandemtune_require(CLI11 libcli11-dev CONFIG)
tandemtune_require(fmt libfmt-dev CONFIG)
# xsimd is header-only in /usr/include; its target is not linked (Debian's names an xtl library
# that does not exist), it is only required to be there.
tandemtune_require(xsimd libxsimd-dev 8.0 CONFIG)
tandemtune_require(OpenMP "g++ (libgomp1)")
tandemtune_require(Ceres libceres-dev CONFIG)

# Debian ships NLopt's C library config in cmake/nlopt and the C++ build in cmake/nlopt_cxx; both are
# named NLoptConfig.cmake. Ask for the C++ one explicitly.
find_package(NLopt CONFIG QUIET
             HINTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx
             PATH_SUFFIXES cmake/nlopt_cxx lib/cmake/nlopt_cxx)
if(NOT TARGET NLopt::nlopt_cxx)
  message(FATAL_ERROR "tandemtune: NLopt (C++ API) not found; install the Debian package "
                      "'libnlopt-cxx-dev' (scripts/install-deps.sh installs every dependency)")
endif()

# MPI is optional: without it the tool builds and works on one process.
if(TANDEMTUNE_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  if(NOT MPI_CXX_FOUND)
    message(STATUS "tandemtune: MPI not found (Debian: libopenmpi-dev openmpi-bin); building without it")
    set(TANDEMTUNE_MPI OFF)
  endif()
endif()

# The Python module is optional too: Debian's interpreter (/usr/bin/python3, which sees Debian's
# python3-* packages) and pybind11 (pybind11-dev). An instrumented module cannot load into an
# uninstrumented interpreter, so the sanitizer and fuzzing builds go without it.
if(TANDEMTUNE_PYTHON AND (TANDEMTUNE_SANITIZE OR TANDEMTUNE_FUZZ))
  set(TANDEMTUNE_PYTHON OFF)
endif()
if(TANDEMTUNE_PYTHON)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3.9 COMPONENTS Interpreter Development.Module QUIET)
  if(Python_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(NOT Python_FOUND OR NOT pybind11_FOUND)
    message(STATUS "tandemtune: Python or pybind11 not found (Debian: python3-dev pybind11-dev); "
                   "building without the Python module")
    set(TANDEMTUNE_PYTHON OFF)
  endif()
endif()

if(TANDEMTUNE_BUILD_TESTS)
  tandemtune_require(GTest "libgtest-dev libgmock-dev" CONFIG)
endif()

if(TANDEMTUNE_BUILD_BENCHMARKS)
  tandemtune_require(benchmark libbenchmark-dev CONFIG)
endif()
