# tandemtune::core — the simulator core: scenario and its schema, model, right-hand side,
# integrators (RK4, CVODE) and metrics (docs/model.md §1–§5). No file I/O: text in, numbers out.
# The core's internal headers (lib/internal, included as tandemtune/core/internal/…): the
# integrator interface, the run's steps, the library's loops, the random streams and the hash.
# In-tree libraries and tests link this target; nothing of it is installed.
add_library(tandemtune_core_internal INTERFACE)
target_include_directories(tandemtune_core_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/internal)

tandemtune_library(core
  SOURCES src/scenario.cpp src/scenario_schema.cpp src/scenario_yaml.cpp src/model.cpp
          src/simulator.cpp src/rk4.cpp src/dopri.cpp src/arkode.cpp src/cvode.cpp src/text.cpp src/state_layout.cpp
          src/jacobian.cpp src/sampled.cpp src/spectrum.cpp src/serial_vector_ops.cpp
          src/uncertainty.cpp src/composition.cpp src/run_numerics.cpp src/linear_ports.cpp src/linear_system.cpp
          src/disturbance.cpp
          src/batch.cpp src/batch_avx512.cpp src/batch_avx2.cpp src/batch_sse2.cpp
  PUBLIC fmt::fmt
  PRIVATE $<BUILD_INTERFACE:tandemtune_core_internal> yaml-cpp Ceres::ceres Eigen3::Eigen SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunmatrixsparse_shared
          SUNDIALS::sunlinsolklu_shared)
# version.hpp is generated into the build tree.
configure_file(include/tandemtune/core/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/include/tandemtune/core/version.hpp @ONLY)
target_include_directories(tandemtune_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)

# Batches of runs (batch.hpp): each kernel file is compiled for its instruction set and chosen at
# run time. (No contraction into fused multiply-adds: the top-level CMakeLists.txt turns it off
# everywhere, so that a lane's arithmetic is the scalar run's, bit for bit; lanes.hpp.)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  # -O3 in every build type: inlined, the helpers a kernel calls leave no copy of their own that
  # the linker could pick for code running on a CPU without the instruction set.
  # (GCC 12's own AVX-512 header warns of its `__m512d __Y = __Y;`, the undefined vector it
  # returns on purpose: that warning is off for this file.)
  set_source_files_properties(src/batch_avx512.cpp PROPERTIES
                              COMPILE_OPTIONS "-mavx512f;-O3;-Wno-uninitialized")
  set_source_files_properties(src/batch_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-O3")
endif()
