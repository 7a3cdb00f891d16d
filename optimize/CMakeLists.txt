# tandemtune::optimize — the sweep engine and NLopt refinement (issue 3). For now only the target
# and its dependencies, so the build proves they are found.
add_library(tandemtune_optimize INTERFACE)
add_library(tandemtune::optimize ALIAS tandemtune_optimize)
target_link_libraries(tandemtune_optimize INTERFACE tandemtune::core NLopt::nlopt_cxx OpenMP::OpenMP_CXX)
