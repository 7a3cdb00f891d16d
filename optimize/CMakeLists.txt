# tandemtune::optimize — sweep grids, the parallel sweep engine (OpenMP) and NLopt refinement
# (docs/optimize.md). No I/O: the CLI owns files, checkpoints and progress.
add_library(tandemtune_optimize
  src/grid.cpp
  src/sweep.cpp
  src/refine.cpp
  src/table.cpp
)
add_library(tandemtune::optimize ALIAS tandemtune_optimize)
set_target_properties(tandemtune_optimize PROPERTIES EXPORT_NAME optimize)
target_include_directories(tandemtune_optimize PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(tandemtune_optimize
  PUBLIC tandemtune::core
  PRIVATE tandemtune_warnings NLopt::nlopt_cxx OpenMP::OpenMP_CXX)
# Consumers of the installed package compile with the standard the headers need.
target_compile_features(tandemtune_optimize PUBLIC cxx_std_20)
