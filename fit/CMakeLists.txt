# tandemtune::fit — the gain schedule: its forms, the Ceres ANFIS-style TS fitter, the linear fits
# of the other forms, JSON and the exporters (docs/fit.md). Text in, text out: the pipeline reads
# tables, the CLI owns the files.
tandemtune_library(fit
  SOURCES src/schedule_model.cpp src/ts_fit.cpp src/model_json.cpp src/exporters.cpp src/export_cpp.cpp src/export_fis.cpp src/export_fll.cpp src/form_fit.cpp
  PUBLIC fmt::fmt tandemtune::core
  PRIVATE Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json)
