# tandemtune::pipeline — the pipeline as a library: the long jobs (sweep, table, validate) with
# their stages, result stores and distributor, the CSV tables, the schedule fit from a table, the
# time series, the figures' data and the report; files read with bounds and written atomically.
# Its I/O is what those names say (checkpoints and result files); it never prints.
add_library(tandemtune_pipeline
  src/file_io.cpp
  src/checkpoint.cpp
  src/records.cpp
  src/result_store.cpp
  src/stages.cpp
  src/jobs.cpp
  src/tables.cpp
  src/schedule.cpp
  src/timeseries.cpp
  src/figures.cpp
  src/report.cpp
)
add_library(tandemtune::pipeline ALIAS tandemtune_pipeline)
set_target_properties(tandemtune_pipeline PROPERTIES EXPORT_NAME pipeline)
target_include_directories(tandemtune_pipeline PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(tandemtune_pipeline
  PUBLIC tandemtune::core tandemtune::optimize tandemtune::fit
  PRIVATE tandemtune_warnings nlohmann_json::nlohmann_json)
# Consumers of the installed package compile with the standard the headers need.
target_compile_features(tandemtune_pipeline PUBLIC cxx_std_20)
