# tandemtune::pipeline — the pipeline as a library: the long jobs (sweep, table, validate) with
# their stages, result stores and distributor, the CSV tables beside their readers, the schedule
# fitted from a table, the schedule tuned end to end (NLopt) and the comparison of its forms, the
# time series, the figures' data, the report, a whole run into a folder and the benchmark figures. Its I/O is what those names say (checkpoints and result files); it
# never prints.
tandemtune_library(pipeline
  SOURCES src/file_io.cpp src/checkpoint.cpp src/records.cpp src/result_store.cpp src/stages.cpp
          src/jobs.cpp src/tables.cpp src/schedule.cpp src/timeseries.cpp src/figures.cpp
          src/report.cpp src/run_folder.cpp src/benchmark.cpp src/physical_bench.cpp src/analyze.cpp
          src/study.cpp src/tune_schedule.cpp src/calibrate.cpp src/grid_request.cpp
          src/acceptance.cpp src/controller_export.cpp src/sil.cpp
  PUBLIC tandemtune::core tandemtune::optimize tandemtune::fit
  PRIVATE nlohmann_json::nlohmann_json Eigen3::Eigen OpenMP::OpenMP_CXX NLopt::nlopt_cxx ${CMAKE_DL_LIBS}
          Ceres::ceres)
