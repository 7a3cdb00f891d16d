# Google Benchmark micro-benchmarks of the simulator core; `tandemtune bench` measures
# the sweep as a whole.
add_executable(tandemtune_benchmarks benchmarks.cpp)
target_link_libraries(tandemtune_benchmarks PRIVATE tandemtune::core benchmark::benchmark tandemtune_warnings)
