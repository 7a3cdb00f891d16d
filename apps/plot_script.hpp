// The plotting scripts (the library's RunFigureScript, figures.hpp) as the CLI runs them: under MPI
// only rank 0 draws; a refused input is an InputError, another failure a std::runtime_error.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "tandemtune/studies/figures.hpp"

namespace tandemtune::cli {

/// scripts/<script> on a folder: the figures/… lines it prints (and plot.py's matplotlib version).
DrawnFigures RunFolderScript(const char* script, const std::string& dir);
/// scripts/plot.py, study_plot.py and calibration_plot.py on their folders.
DrawnFigures RunPlotScript(const std::string& dir);
DrawnFigures RunStudyPlotScript(const std::string& dir);
DrawnFigures RunCalibrationPlotScript(const std::string& dir);

/// draw(dir), a script's failure (not an input it refuses) turned into a warning and
/// DrawnFigures::problem: a run's results stand when only its figures fail, and its report says so.
DrawnFigures DrawOrSay(const std::function<DrawnFigures(const std::string&)>& draw,
                       const std::string& dir);

/// scripts/stability_map.py: the right-most eigenvalue's real part over the (mass, gain) grid of
/// each `analyze` CSV, one panel per file, with the stability boundary, into `png` (and its .svg).
void DrawStabilityMap(const std::vector<std::string>& csvs, const std::string& png);

}  // namespace tandemtune::cli
