# tandemtune::mpi — the MPI Distributor of the pipeline (optional: built when MPI is found).
add_library(tandemtune_mpi src/mpi_distributor.cpp)
add_library(tandemtune::mpi ALIAS tandemtune_mpi)
set_target_properties(tandemtune_mpi PROPERTIES EXPORT_NAME mpi)
target_include_directories(tandemtune_mpi PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(tandemtune_mpi PUBLIC tandemtune::pipeline MPI::MPI_CXX
                                     PRIVATE tandemtune_warnings)
target_compile_features(tandemtune_mpi PUBLIC cxx_std_20)
