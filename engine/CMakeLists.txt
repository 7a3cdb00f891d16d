# tandemtune::engine — the pipeline's engine and its file formats: the long jobs (sweep, table,
# validate) with their stages, result stores, checkpoints and distributor, the grid request, the CSV
# tables beside their readers, the time series, the schedule fitted from a table, the hover
# analysis and the acceptance limits the jobs' verdicts use. Its I/O is what those names say
# (checkpoints and result files); it never prints.
tandemtune_library(engine
  SOURCES src/file_io.cpp src/checkpoint.cpp src/records.cpp src/result_store.cpp src/stages.cpp
          src/jobs.cpp src/csv_tables.cpp src/fit_schedule.cpp src/timeseries.cpp src/analyze.cpp
          src/grid_request.cpp src/acceptance.cpp src/scenario_inputs.cpp src/ulog.cpp
          src/manoeuvre_log.cpp
  PUBLIC tandemtune::core tandemtune::optimize tandemtune::fit
  PRIVATE $<BUILD_INTERFACE:tandemtune_core_internal> nlohmann_json::nlohmann_json Eigen3::Eigen
          OpenMP::OpenMP_CXX)
