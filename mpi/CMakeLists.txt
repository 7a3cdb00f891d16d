# tandemtune::mpi — the MPI Distributor of the pipeline (optional: built when MPI is found).
tandemtune_library(mpi
  SOURCES src/mpi_distributor.cpp
  PUBLIC tandemtune::engine MPI::MPI_CXX)
