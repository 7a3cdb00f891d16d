# tandemtune::fit — the Takagi–Sugeno gain schedule: model, Ceres ANFIS-style fitter, JSON, table
# reading and the exporters (docs/fit.md). Text in, text out: the CLI owns the files.
add_library(tandemtune_fit
  src/ts_model.cpp
  src/ts_fit.cpp
  src/ts_json.cpp
  src/exporters.cpp
)
add_library(tandemtune::fit ALIAS tandemtune_fit)
set_target_properties(tandemtune_fit PROPERTIES EXPORT_NAME fit)
target_include_directories(tandemtune_fit PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(tandemtune_fit
  PUBLIC fmt::fmt tandemtune::core
  PRIVATE tandemtune_warnings Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json)
# Consumers of the installed package compile with the standard the headers need.
target_compile_features(tandemtune_fit PUBLIC cxx_std_20)
