# The one CLI, `tandemtune`: flags, files, threads and progress live here and nowhere else.
add_executable(tandemtune
  main.cpp
  cli_common.cpp
  cmd_scenario.cpp
  cmd_simulate.cpp
  timeseries.cpp
  cmd_sweep.cpp
  cmd_fit.cpp
  long_run.cpp
  jobs.cpp
  cmd_run.cpp
  report.cpp
  cmd_bench.cpp
  distributed.cpp
  sweep_stage.cpp
)
target_compile_definitions(tandemtune PRIVATE TANDEMTUNE_VERSION="${PROJECT_VERSION}"
                                             TANDEMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(tandemtune PRIVATE tandemtune::core tandemtune::optimize tandemtune::fit CLI11::CLI11 fmt::fmt
                                         nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX tandemtune_warnings)
if(TANDEMTUNE_MPI)
  target_link_libraries(tandemtune PRIVATE MPI::MPI_CXX)
  target_compile_definitions(tandemtune PRIVATE TANDEMTUNE_HAVE_MPI)
endif()
