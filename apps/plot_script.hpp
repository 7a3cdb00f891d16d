// The plotting scripts as the CLI runs them (figures.hpp's RunFigureScript; cli_common.cpp): under
// MPI only rank 0 draws; a refused input is an InputError, another failure a std::runtime_error.
#pragma once

#include <functional>
#include <string>

#include "tandemtune/studies/figures.hpp"

namespace tandemtune::cli {

/// scripts/<script> on a folder: the figures/… lines it prints (and plot.py's matplotlib version).
DrawnFigures RunFolderScript(const char* script, const std::string& dir);
DrawnFigures RunPlotScript(const std::string& dir);             ///< scripts/plot.py
DrawnFigures RunCalibrationPlotScript(const std::string& dir);  ///< scripts/calibration_plot.py

/// draw(dir), a script's failure (not an input it refuses) turned into a warning and
/// DrawnFigures::problem: a run's results stand when only its figures fail, and its report says so.
DrawnFigures DrawOrSay(const std::function<DrawnFigures(const std::string&)>& draw,
                       const std::string& dir);

}  // namespace tandemtune::cli
