# tandemtune::core — the simulator core: scenario and its schema, model, right-hand side,
# integrators (RK4, CVODE) and metrics (docs/model.md §1–§5). No file I/O: text in, numbers out.
add_library(tandemtune_core
  src/scenario.cpp
  src/scenario_schema.cpp
  src/scenario_yaml.cpp
  src/model.cpp
  src/simulator.cpp
  src/rk4.cpp
  src/cvode.cpp
  src/text.cpp
  src/state_layout.cpp
)
add_library(tandemtune::core ALIAS tandemtune_core)
set_target_properties(tandemtune_core PROPERTIES EXPORT_NAME core)
configure_file(include/tandemtune/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/include/tandemtune/version.hpp @ONLY)
target_include_directories(tandemtune_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(tandemtune_core
  PUBLIC fmt::fmt
  PRIVATE tandemtune_warnings yaml-cpp SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared)
# Consumers of the installed package compile with the standard the headers need.
target_compile_features(tandemtune_core PUBLIC cxx_std_20)
