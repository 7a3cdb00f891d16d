cmake_minimum_required(VERSION 3.22)
project(tandemtune VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Offline gain scheduling for two quadrotors carrying one beam")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TANDEMTUNE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(TANDEMTUNE_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(TANDEMTUNE_MPI "Share sweep, table and validate across MPI ranks (on when MPI is found)" ON)
option(TANDEMTUNE_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TANDEMTUNE_FUZZ "Build the libFuzzer harnesses (clang; scripts/fuzz.sh): alone, or with TANDEMTUNE_SANITIZE beside everything else" OFF)
option(TANDEMTUNE_NATIVE "Tune for this machine's CPU (-march=native); never the default" OFF)
option(TANDEMTUNE_PYTHON "Build the Python module (on when pybind11 and Python are found)" ON)

# One place for the project's warning flags; every target links it.
add_library(tandemtune_warnings INTERFACE)
target_compile_options(tandemtune_warnings INTERFACE -Wall -Wextra -Wpedantic)
set_target_properties(tandemtune_warnings PROPERTIES EXPORT_NAME warnings)

if(TANDEMTUNE_NATIVE)
  add_compile_options(-march=native)
endif()
# No multiply-add is fused anywhere: a right-hand side instantiated for a double in any file must
# compute what a batch's lane does (lib/include/tandemtune/core/lanes.hpp), with -march=native too.
add_compile_options(-ffp-contract=off)

set(TANDEMTUNE_SANITIZE_FLAGS "-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer")
if(TANDEMTUNE_SANITIZE)
  separate_arguments(_sanitize UNIX_COMMAND "${TANDEMTUNE_SANITIZE_FLAGS}")
  add_compile_options(${_sanitize})
  add_link_options(${_sanitize})
endif()

if(TANDEMTUNE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "tandemtune: -DTANDEMTUNE_FUZZ=ON needs clang (CXX=clang++; Debian package 'clang')")
  endif()
  if(NOT TANDEMTUNE_SANITIZE)
    set(TANDEMTUNE_BUILD_TESTS OFF)
    set(TANDEMTUNE_BUILD_BENCHMARKS OFF)
  endif()
  # Line tables only: file and line in every sanitizer and fuzzer report, at a fraction of the
  # build time and size of full debug information. The coverage that guides the fuzzers is compiled
  # into the readers they drive only (tandemtune_fuzzed_sources below): elsewhere it would guide
  # nothing and costs a third of the compile time.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -gline-tables-only)
  add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/Dependencies.cmake)
include(cmake/TandemtuneLibrary.cmake)
include(cmake/Precompiled.cmake)

add_subdirectory(lib)
add_subdirectory(fit)
add_subdirectory(optimize)
add_subdirectory(engine)
add_subdirectory(studies)
if(TANDEMTUNE_MPI)
  add_subdirectory(mpi)
endif()
tandemtune_precompile_libraries()
if(TANDEMTUNE_FUZZ)
  # The readers the harnesses feed (fuzz/): each is compiled alone, outside its library's unity
  # sources and precompiled header, with the coverage that guides libFuzzer.
  tandemtune_fuzzed_sources(lib src/scenario.cpp src/scenario_schema.cpp src/scenario_yaml.cpp
                            src/text.cpp)
  tandemtune_fuzzed_sources(fit src/model_json.cpp src/exporters.cpp src/export_cpp.cpp
                            src/export_fis.cpp src/export_fll.cpp)
  tandemtune_fuzzed_sources(engine src/checkpoint.cpp src/records.cpp src/csv_tables.cpp
                            src/ulog.cpp)
  tandemtune_fuzzed_sources(studies src/calibrate.cpp)
  add_subdirectory(fuzz)
  if(NOT TANDEMTUNE_SANITIZE)
    return()
  endif()
endif()
if(TANDEMTUNE_BUILD_TESTS)
  enable_testing()
endif()
# The Python module before the tool and the tests: Ninja starts ready work in the order of its
# build file, and the module's file and its link-time-optimised link are the build's two longest
# serial steps; last, they ran alone at its end.
if(TANDEMTUNE_PYTHON)  # after enable_testing(): it registers its pytest suites with CTest
  add_subdirectory(python)
endif()
add_subdirectory(apps)
# Under the sanitizers the front end is compiled without optimisation: its run time is the
# libraries' (-O1), and unoptimised code is checked at least as closely, at half the compile time.
if(TANDEMTUNE_SANITIZE)
  target_compile_options(tandemtune_cli PRIVATE -O0)
endif()
tandemtune_precompile(tandemtune_cli)
if(TANDEMTUNE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(TANDEMTUNE_BUILD_TESTS)
  add_subdirectory(tests)
endif()

# Install: the CLI, the libraries with their headers, the plotting script, and a CMake package so
# that a separate project can `find_package(tandemtune)`.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(_tandemtune_libraries tandemtune_core tandemtune_optimize tandemtune_fit tandemtune_engine
                           tandemtune_studies)
if(TANDEMTUNE_MPI)
  list(APPEND _tandemtune_libraries tandemtune_mpi)
endif()
install(TARGETS ${_tandemtune_libraries} tandemtune_warnings
        EXPORT tandemtuneTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The C++ API reference (docs/api): `cmake --build build --target api_docs`; a Doxygen warning fails it.
find_program(TANDEMTUNE_DOXYGEN doxygen)
if(TANDEMTUNE_DOXYGEN)
  configure_file(docs/api/Doxyfile.in ${PROJECT_BINARY_DIR}/docs/api/Doxyfile @ONLY)
  add_custom_target(api_docs
    COMMAND ${TANDEMTUNE_DOXYGEN} ${PROJECT_BINARY_DIR}/docs/api/Doxyfile
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    COMMENT "The C++ API reference into ${PROJECT_BINARY_DIR}/docs/api/html"
    VERBATIM)
endif()

install(TARGETS tandemtune RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY lib/include/tandemtune optimize/include/tandemtune fit/include/tandemtune
                  engine/include/tandemtune studies/include/tandemtune
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN "*.in" EXCLUDE)
if(TANDEMTUNE_MPI)
  install(DIRECTORY mpi/include/tandemtune DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()
install(FILES ${PROJECT_BINARY_DIR}/lib/include/tandemtune/core/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tandemtune/core)
install(PROGRAMS scripts/plot.py scripts/stability_map.py scripts/study_plot.py scripts/tune_plot.py
  scripts/calibration_plot.py scripts/sil_plot.py scripts/margins_map.py scripts/bode_plot.py
  DESTINATION ${CMAKE_INSTALL_DATADIR}/tandemtune)
install(EXPORT tandemtuneTargets NAMESPACE tandemtune::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tandemtune)
configure_package_config_file(cmake/tandemtuneConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/tandemtuneConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tandemtune)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/tandemtuneConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/tandemtuneConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/tandemtuneConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tandemtune)
