// scripts/plot.py, run on a folder to draw its figures (matplotlib from Debian, /usr/bin/python3).
#pragma once

#include <string>

#include "tandemtune/figures.hpp"

namespace tandemtune::cli {

/// The plotting script: $TANDEMTUNE_PLOT_SCRIPT, else beside the installed executable
/// (<prefix>/share/tandemtune/plot.py), else the source tree's scripts/plot.py. Run without a
/// shell; InputError when it refuses an input, std::runtime_error when it fails otherwise. Under
/// MPI only rank 0 draws.
DrawnFigures RunPlotScript(const std::string& dir);

}  // namespace tandemtune::cli
