include(GoogleTest)

# One executable per area; every test is registered with CTest through gtest_discover_tests.
# COST n makes CTest start the executable's tests before the others (a fresh build has no timing
# data): the long ones then overlap with the rest instead of running alone at the end.
# Labels, matched as regular expressions (`ctest -L unit`, `ctest -LE slow`): `unit` for in-process
# tests, `cli` for tests that run the tool, `unit_slow` or `cli_slow` for the executables given a
# COST, `python` for the pytest suites. WHOLE registers the executable as one CTest test instead of
# one per GoogleTest test, for suites whose tests share what SetUpTestSuite made.

# The tests' own code sets up, runs and compares; the libraries it calls keep the build's flags. It
# is compiled without optimisation, at half the compile time or less, and runs as long: its time
# is the libraries' (the tool's front end under the sanitizers too: the top-level CMakeLists.txt).
# COMPUTES marks the exceptions, whose own code instantiates the computation (the fit, the noise
# statistics, the batch kernels' sine, the software-in-the-loop replays, the source lint's regular
# expressions), which ran up to 12 times longer unoptimised under the sanitizers: they are
# compiled at -O1 (in Release; at the build's own -O1 under the sanitizers).
set(_test_options -O0)
set(_computes_options "")
if(CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo)$")
  set(_computes_options -O1)
endif()

# The tests' precompiled header (cmake/Precompiled.cmake), compiled once in a target of its own that
# every test executable reuses: GoogleTest and the standard and third-party headers the tests
# include. Its flags and definitions are the ones every test has (FMT_SHARED from the core), at -O0;
# the tests marked COMPUTES have a second one at their -O1.
function(tandemtune_test_pch_host host)
  file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/${host}.cpp
       CONTENT "// The precompiled header of the tests, compiled here once.\n")
  add_executable(${host} ${CMAKE_CURRENT_BINARY_DIR}/${host}.cpp)
  target_link_libraries(${host} PRIVATE tandemtune::core tandemtune_core_internal
                        GTest::gtest_main Eigen3::Eigen nlohmann_json::nlohmann_json
                        tandemtune_warnings)
  target_compile_options(${host} PRIVATE ${ARGN})
  tandemtune_precompile(${host} <gtest/gtest.h> <fmt/format.h> <xsimd/xsimd.hpp>
                        <nlohmann/json.hpp> <Eigen/Dense> <filesystem> <fstream> <sstream>
                        <regex> <set> <random> <chrono>)
endfunction()
if(TANDEMTUNE_PCH)
  tandemtune_test_pch_host(tandemtune_test_pch ${_test_options})
  tandemtune_test_pch_host(tandemtune_computes_test_pch ${_computes_options})
endif()

function(tandemtune_test name)
  cmake_parse_arguments(ARG "WHOLE;COMPUTES" "COST;LABEL" "" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  # In-process tests may look inside the core (its internal headers).
  target_link_libraries(${name} PRIVATE tandemtune::core tandemtune_core_internal GTest::gtest_main
                                        tandemtune_warnings)
  if(ARG_COMPUTES)
    target_compile_options(${name} PRIVATE ${_computes_options})
    set(_pch tandemtune_computes_test_pch)
  else()
    target_compile_options(${name} PRIVATE ${_test_options})
    set(_pch tandemtune_test_pch)
  endif()
  if(TANDEMTUNE_PCH)
    target_precompile_headers(${name} REUSE_FROM ${_pch})
  endif()
  if(ARG_WHOLE)
    add_test(NAME ${name} COMMAND ${name})
    if(ARG_COST)
      set_tests_properties(${name} PROPERTIES COST ${ARG_COST} LABELS ${ARG_LABEL}_slow)
    else()
      set_tests_properties(${name} PROPERTIES LABELS ${ARG_LABEL})
    endif()
  elseif(ARG_COST)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                         PROPERTIES COST ${ARG_COST} LABELS ${ARG_LABEL}_slow)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${ARG_LABEL})
  endif()
endfunction()

# A test that runs the real tool: TANDEMTUNE_CLI is the released binary, TANDEMTUNE_CLI_HOOKS the
# test build with the fault hooks (apps/fault_hooks.cpp).
function(tandemtune_cli_test name)
  tandemtune_test(${name} ${ARGN} LABEL cli)
  target_compile_definitions(${name} PRIVATE
    TANDEMTUNE_CLI="$<TARGET_FILE:tandemtune>"
    TANDEMTUNE_CLI_HOOKS="$<TARGET_FILE:tandemtune_test_hooks>"
    TANDEMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} tandemtune tandemtune_test_hooks)
endfunction()

tandemtune_test(scenario_test scenario_test.cpp)
tandemtune_test(status_test status_test.cpp)
tandemtune_test(dynamics_test dynamics_test.cpp)
tandemtune_test(simulator_test simulator_test.cpp)
tandemtune_test(linear_analysis_test linear_analysis_test.cpp)
target_link_libraries(linear_analysis_test PRIVATE Eigen3::Eigen)
tandemtune_test(batch_test batch_test.cpp COMPUTES)
# The kernels' object files, whose shared symbols the test reads with nm.
target_compile_definitions(batch_test PRIVATE
  "TANDEMTUNE_CORE_OBJECTS=\"$<JOIN:$<TARGET_OBJECTS:tandemtune_core>,:>\"")
tandemtune_test(autodiff_test autodiff_test.cpp)
# A follower law defined under tests/parts and registered in one line (docs/design.md): it reaches
# the baseline batch kernel through the core's private kernel header.
tandemtune_test(parts_test parts_test.cpp)
target_include_directories(parts_test PRIVATE ${PROJECT_SOURCE_DIR}/lib/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(parts_test PRIVATE tandemtune::optimize Ceres::ceres)
tandemtune_test(far_end_integral_test far_end_integral_test.cpp)
tandemtune_test(force_washout_test force_washout_test.cpp)
tandemtune_test(rigid_grip_test rigid_grip_test.cpp)
tandemtune_test(preflight_test preflight_test.cpp)
tandemtune_test(physical_test physical_test.cpp)
# The default path's verdicts against the reference at 300 points: started first.
tandemtune_test(verdict_test verdict_test.cpp COST 50)
target_link_libraries(verdict_test PRIVATE Eigen3::Eigen)
target_link_libraries(autodiff_test PRIVATE Ceres::ceres)
# The core's private vector operations against the SUNDIALS library's own.
tandemtune_test(serial_ops_test serial_ops_test.cpp)
target_include_directories(serial_ops_test PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
target_link_libraries(serial_ops_test PRIVATE SUNDIALS::nvecserial_shared)

tandemtune_cli_test(cli_test cli_test.cpp)
tandemtune_cli_test(physical_cli_test physical_cli_test.cpp)
tandemtune_cli_test(analysis_cli_test analysis_cli_test.cpp)
target_link_libraries(physical_cli_test PRIVATE tandemtune::studies nlohmann_json::nlohmann_json)

tandemtune_test(pipeline_test pipeline_test.cpp)
target_link_libraries(pipeline_test PRIVATE tandemtune::studies)
target_compile_definitions(pipeline_test PRIVATE TANDEMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

tandemtune_test(optimize_test optimize_test.cpp)
tandemtune_test(robust_test robust_test.cpp)
tandemtune_test(disturbance_test disturbance_test.cpp COMPUTES)
tandemtune_test(objective_test objective_test.cpp)
target_link_libraries(robust_test PRIVATE tandemtune::optimize)
target_link_libraries(optimize_test PRIVATE tandemtune::optimize)

tandemtune_cli_test(sweep_cli_test sweep_cli_test.cpp)
tandemtune_cli_test(robust_cli_test robust_cli_test.cpp)
tandemtune_cli_test(multigain_cli_test multigain_cli_test.cpp)
target_link_libraries(multigain_cli_test PRIVATE tandemtune::studies)
tandemtune_cli_test(tuning_limits_test tuning_limits_test.cpp)
tandemtune_cli_test(controller_test controller_test.cpp)
target_link_libraries(controller_test PRIVATE tandemtune::studies)
target_compile_definitions(controller_test PRIVATE TANDEMTUNE_CXX_COMPILER="${CMAKE_CXX_COMPILER}")
target_link_libraries(tuning_limits_test PRIVATE tandemtune::studies)
target_link_libraries(robust_cli_test PRIVATE tandemtune::studies)

# Exporters against the in-memory model, the compiled header and the real fuzzylite CLI.
tandemtune_test(export_test export_test.cpp)
target_link_libraries(export_test PRIVATE tandemtune::fit)
target_compile_definitions(export_test PRIVATE
  TANDEMTUNE_CXX_COMPILER="${CMAKE_CXX_COMPILER}"
  TANDEMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

tandemtune_test(fit_test fit_test.cpp COMPUTES)
target_link_libraries(fit_test PRIVATE tandemtune::fit tandemtune::studies Eigen3::Eigen)

tandemtune_test(ulog_test ulog_test.cpp)
target_link_libraries(ulog_test PRIVATE tandemtune::engine)
target_compile_definitions(ulog_test PRIVATE TANDEMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
tandemtune_test(manoeuvre_test manoeuvre_test.cpp)
target_link_libraries(manoeuvre_test PRIVATE tandemtune::engine)
tandemtune_test(tables_test tables_test.cpp)
target_link_libraries(tables_test PRIVATE tandemtune::studies)
target_compile_definitions(fit_test PRIVATE TANDEMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

tandemtune_cli_test(fit_cli_test fit_cli_test.cpp)
tandemtune_cli_test(acceptance_test acceptance_test.cpp)
target_link_libraries(acceptance_test PRIVATE tandemtune::studies nlohmann_json::nlohmann_json)

tandemtune_cli_test(octave_test octave_test.cpp)
target_link_libraries(octave_test PRIVATE tandemtune::fit)

tandemtune_cli_test(run_test run_test.cpp)
target_compile_definitions(run_test PRIVATE
  TANDEMTUNE_BINARY_DIR="${PROJECT_BINARY_DIR}"
  TANDEMTUNE_CONSUMER_FLAGS="$<$<BOOL:${TANDEMTUNE_SANITIZE}>:${TANDEMTUNE_SANITIZE_FLAGS}>")

tandemtune_test(article_data_test article_data_test.cpp)
target_include_directories(article_data_test PRIVATE ${PROJECT_SOURCE_DIR}/studies/src)
target_compile_definitions(article_data_test PRIVATE TANDEMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

tandemtune_cli_test(signal_test signal_test.cpp)

tandemtune_cli_test(safety_test safety_test.cpp)

tandemtune_cli_test(report_test report_test.cpp)
# What whole runs find and report, in process: the suite shares its runs, so it is one CTest test.
tandemtune_test(run_folder_test run_folder_test.cpp WHOLE COST 100)
target_link_libraries(run_folder_test PRIVATE tandemtune::studies)
target_compile_definitions(run_folder_test PRIVATE TANDEMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(safety_test PRIVATE tandemtune::studies)

if(TANDEMTUNE_MPI)
  tandemtune_cli_test(mpi_test mpi_test.cpp)
  target_compile_definitions(mpi_test PRIVATE TANDEMTUNE_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()

tandemtune_cli_test(tune_schedule_test tune_schedule_test.cpp)
target_link_libraries(tune_schedule_test PRIVATE tandemtune::studies)
# The longest tests of the suite (under the sanitizers, one takes three minutes).
tandemtune_cli_test(calibrate_test calibrate_test.cpp COST 1000)
target_link_libraries(calibrate_test PRIVATE tandemtune::studies)

# The suites whose messages name paths, again under a TMPDIR of 200 characters: a message keeps a
# deep path whole (EchoPath), and nothing in the tests assumes a short one.
set(_deep_tmp "${CMAKE_CURRENT_BINARY_DIR}/deep_tmp")
string(LENGTH "${_deep_tmp}" _deep_length)
math(EXPR _pad "200 - ${_deep_length} - 1")
if(_pad GREATER 0)
  string(REPEAT "d" ${_pad} _deep_name)
  set(_deep_tmp "${_deep_tmp}/${_deep_name}")
endif()
file(MAKE_DIRECTORY "${_deep_tmp}")
foreach(_suite pipeline_test safety_test)
  add_test(NAME deep_tmpdir.${_suite} COMMAND ${_suite})
  # COST: each reruns a whole suite in one process (the safety suite's is among the longest tests),
  # so it starts among the first instead of running alone at the end.
  set_tests_properties(deep_tmpdir.${_suite} PROPERTIES LABELS cli COST 30)
  set_tests_properties(deep_tmpdir.${_suite} PROPERTIES ENVIRONMENT "TMPDIR=${_deep_tmp}")
endforeach()

# Software in the loop: the exported controller compiled and flown against the continuous law.
tandemtune_test(sil_test sil_test.cpp COMPUTES)
target_link_libraries(sil_test PRIVATE tandemtune::studies)
target_compile_definitions(sil_test PRIVATE TANDEMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The libraries name fields, the front ends spell them.
tandemtune_test(layering_test layering_test.cpp COMPUTES)
target_compile_definitions(layering_test PRIVATE TANDEMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
