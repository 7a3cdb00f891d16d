# tandemtune::core — the simulator core: scenario and its schema, model, right-hand side,
# integrators (RK4, CVODE) and metrics (docs/model.md §1–§5). No file I/O: text in, numbers out.
tandemtune_library(core
  SOURCES src/scenario.cpp src/scenario_schema.cpp src/scenario_yaml.cpp src/model.cpp
          src/simulator.cpp src/rk4.cpp src/cvode.cpp src/text.cpp src/state_layout.cpp
          src/jacobian.cpp src/serial_vector_ops.cpp
          src/uncertainty.cpp
          src/disturbance.cpp
  PUBLIC fmt::fmt
  PRIVATE yaml-cpp Ceres::ceres Eigen3::Eigen SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunmatrixsparse_shared
          SUNDIALS::sunlinsolklu_shared)
# version.hpp is generated into the build tree.
configure_file(include/tandemtune/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/include/tandemtune/version.hpp @ONLY)
target_include_directories(tandemtune_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
