# tandemtune::optimize — sweep grids, the parallel sweep engine (OpenMP) and NLopt refinement
# (docs/optimize.md). No I/O: the pipeline owns checkpoints, the CLI files and progress.
tandemtune_library(optimize
  SOURCES src/grid.cpp src/sweep.cpp src/refine.cpp src/table.cpp src/tuning_limits.cpp
  PUBLIC tandemtune::core
  PRIVATE NLopt::nlopt_cxx OpenMP::OpenMP_CXX)
