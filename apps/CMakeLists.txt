# The one CLI, `tandemtune`: flags, files, threads and progress live here and nowhere else.
add_executable(tandemtune
  main.cpp
  cli_common.cpp
  cmd_scenario.cpp
  cmd_simulate.cpp
  cmd_sweep.cpp
  long_run.cpp
  sweep_stage.cpp
)
target_compile_definitions(tandemtune PRIVATE TANDEMTUNE_VERSION="${PROJECT_VERSION}")
target_link_libraries(tandemtune PRIVATE tandemtune::core tandemtune::optimize CLI11::CLI11 fmt::fmt
                                         nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX tandemtune_warnings)
