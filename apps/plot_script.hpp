// scripts/plot.py, run on a folder to draw its figures (matplotlib from Debian, /usr/bin/python3).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "tandemtune/studies/figures.hpp"

namespace tandemtune::cli {

/// The plotting script: $TANDEMTUNE_PLOT_SCRIPT, else beside the installed executable
/// (<prefix>/share/tandemtune/plot.py), else the source tree's scripts/plot.py. Run without a
/// shell; InputError when it refuses an input, std::runtime_error when it fails otherwise. Under
/// MPI only rank 0 draws.
DrawnFigures RunPlotScript(const std::string& dir);

/// scripts/study_plot.py on a study folder (study.hpp): its figures/.
DrawnFigures RunStudyPlotScript(const std::string& dir);

/// scripts/calibration_plot.py on a calibration folder: figures/profile.png and figures/fit.png.
DrawnFigures RunCalibrationPlotScript(const std::string& dir);

/// scripts/<script> on a folder; the figures/… lines it prints.
DrawnFigures RunFolderScript(const char* script, const std::string& dir);

/// draw(dir), a script's failure (not an input it refuses) turned into a warning and
/// DrawnFigures::problem: a run's results stand when only its figures fail, and its report says so.
DrawnFigures DrawOrSay(const std::function<DrawnFigures(const std::string&)>& draw,
                       const std::string& dir);

/// scripts/stability_map.py: the right-most eigenvalue's real part over the (mass, gain) grid of
/// each `analyze` CSV, one panel per file, with the stability boundary, into `png` (and its .svg).
void DrawStabilityMap(const std::vector<std::string>& csvs, const std::string& png);

}  // namespace tandemtune::cli
