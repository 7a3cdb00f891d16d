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

if(TANDEMTUNE_BUILD_TESTS)
  tandemtune_require(GTest "libgtest-dev libgmock-dev" CONFIG)
endif()

if(TANDEMTUNE_BUILD_BENCHMARKS)
  tandemtune_require(benchmark libbenchmark-dev CONFIG)
endif()
