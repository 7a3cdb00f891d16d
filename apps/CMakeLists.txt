# The one CLI, `tandemtune`: flags, files, threads and progress live here and nowhere else.
add_library(tandemtune_cli OBJECT
  main.cpp
  cli_common.cpp
  cmd_simulate.cpp
  cmd_sweep.cpp
  cmd_fit.cpp
  cmd_run.cpp
  cmd_tune.cpp
  cmd_calibrate.cpp
  cmd_sil.cpp
)
target_link_libraries(tandemtune_cli PUBLIC tandemtune::core tandemtune::optimize tandemtune::fit
                                            tandemtune::studies CLI11::CLI11 fmt::fmt
                                            nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
                                     PRIVATE tandemtune_warnings)
# One translation unit for the nine files: each includes CLI11 and the studies' headers, which took
# most of its compile time when parsed nine times.
set_target_properties(tandemtune_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
if(TANDEMTUNE_MPI)
  target_link_libraries(tandemtune_cli PUBLIC tandemtune::mpi)
  target_compile_definitions(tandemtune_cli PRIVATE TANDEMTUNE_HAVE_MPI)
endif()

# The released tool: the fault hooks compiled out (fault_hooks.cpp without TANDEMTUNE_FAULT_HOOKS).
add_executable(tandemtune fault_hooks.cpp)
target_link_libraries(tandemtune PRIVATE tandemtune_cli tandemtune_warnings)

# The same tool with the deterministic fault hooks of docs/reliability.md, for the tests only: it is
# neither installed nor the tool the README runs.
if(TANDEMTUNE_BUILD_TESTS)
  add_executable(tandemtune_test_hooks fault_hooks.cpp)
  target_compile_definitions(tandemtune_test_hooks PRIVATE TANDEMTUNE_FAULT_HOOKS)
  target_link_libraries(tandemtune_test_hooks PRIVATE tandemtune_cli tandemtune_warnings)
endif()
