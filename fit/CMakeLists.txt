# tandemtune::fit — the Takagi–Sugeno gain schedule: model, Ceres ANFIS-style fitter, JSON and the
# exporters (docs/fit.md). Text in, text out: the pipeline reads tables, the CLI owns the files.
tandemtune_library(fit
  SOURCES src/ts_model.cpp src/ts_fit.cpp src/ts_json.cpp src/exporters.cpp
  PUBLIC fmt::fmt tandemtune::core
  PRIVATE Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json)
