# tandemtune::studies — what the pipeline's engine is used for: a whole run into a folder with its
# report and figures' data, the study of laws and grips, the schedule tuned end to end (NLopt) and
# the comparison of its forms, calibration, the controller's export and its software-in-the-loop
# flight, and the benchmark figures. Its I/O is what those names say (result files, the compiled
# controller, the plotting scripts it runs); it never prints.
tandemtune_library(studies
  SOURCES src/figures.cpp src/report.cpp src/run_folder.cpp src/benchmark.cpp src/physical_bench.cpp
          src/study.cpp src/tune_schedule.cpp src/calibrate.cpp src/controller_export.cpp src/sil.cpp
          src/export.cpp
          src/figure_scripts.cpp src/run_request.cpp
  PUBLIC tandemtune::engine
  PRIVATE $<BUILD_INTERFACE:tandemtune_core_internal> nlohmann_json::nlohmann_json Eigen3::Eigen
          OpenMP::OpenMP_CXX NLopt::nlopt_cxx ${CMAKE_DL_LIBS} Ceres::ceres)
# The plotting scripts are found in the source tree when they are not installed (figures.hpp).
set_source_files_properties(src/figure_scripts.cpp PROPERTIES
  COMPILE_DEFINITIONS TANDEMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
