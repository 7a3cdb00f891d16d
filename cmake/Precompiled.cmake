# Precompiled headers (TANDEMTUNE_PCH, on by default): the standard and third-party headers most
# files of a target include, parsed once for the target instead of once per file. Each library and
# the CLI has its own; the test executables share one (tests/CMakeLists.txt).
#
# The libraries' and the CLI's hold only the headers below, the ones with which their object files
# are the same bytes with precompiled headers or without (checked file by file with g++ 12). A
# header parsed ahead of a file that includes it later or not at all can change what g++ makes of
# the file: Eigen, nlohmann/json, CLI11, <filesystem> and <chrono> do (its inlining differs), so they
# are not precompiled there. The tests' code is no output: theirs holds more.
option(TANDEMTUNE_PCH "Precompile the common standard and third-party headers of each target" ON)

set(TANDEMTUNE_PCH_HEADERS <algorithm> <array> <cmath> <cstddef> <cstdint> <functional> <limits>
                           <map> <memory> <optional> <span> <stdexcept> <string> <string_view>
                           <utility> <vector> <fmt/format.h> <xsimd/xsimd.hpp>)

# tandemtune_precompile(<target> [<header>...]): the headers above and these.
function(tandemtune_precompile target)
  if(TANDEMTUNE_PCH)
    target_precompile_headers(${target} PRIVATE ${TANDEMTUNE_PCH_HEADERS} ${ARGN})
  endif()
endfunction()

# Every library's (the top-level CMakeLists.txt, once they all exist).
function(tandemtune_precompile_libraries)
  if(NOT TANDEMTUNE_PCH)
    return()
  endif()
  # The batch kernels compiled for an instruction set of their own cannot share the library's.
  set_source_files_properties(${PROJECT_SOURCE_DIR}/lib/src/batch_avx512.cpp
                              ${PROJECT_SOURCE_DIR}/lib/src/batch_avx2.cpp
                              DIRECTORY ${PROJECT_SOURCE_DIR}/lib
                              PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
  foreach(library core optimize fit engine studies)
    tandemtune_precompile(tandemtune_${library})
  endforeach()
endfunction()

# tandemtune_fuzzed_sources(<folder> <source>...): the sources of the library in <folder> that the
# fuzzers drive, compiled with libFuzzer's coverage. A source with compile options of its own is
# left out of its target's unity sources; the precompiled header, built without the coverage, is
# not used for it.
function(tandemtune_fuzzed_sources folder)
  list(TRANSFORM ARGN PREPEND ${PROJECT_SOURCE_DIR}/${folder}/)
  set_source_files_properties(${ARGN} DIRECTORY ${PROJECT_SOURCE_DIR}/${folder}
                              PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link
                                         SKIP_PRECOMPILE_HEADERS ON)
endfunction()
