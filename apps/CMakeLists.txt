# The one CLI, `tandemtune`: flags, files, threads and progress live here and nowhere else.
add_executable(tandemtune
  main.cpp
  cli_common.cpp
  cmd_scenario.cpp
  cmd_simulate.cpp
)
target_compile_definitions(tandemtune PRIVATE TANDEMTUNE_VERSION="${PROJECT_VERSION}")
target_link_libraries(tandemtune PRIVATE tandemtune::core CLI11::CLI11 fmt::fmt tandemtune_warnings)
