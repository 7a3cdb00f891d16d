// The figures (through the plotting script) and report.md of `tandemtune run` (issue 5).
#pragma once

#include <string>
#include <vector>

#include "jobs.hpp"
#include "tandemtune/file_io.hpp"
#include "tandemtune/ts_model.hpp"

namespace tandemtune::cli {

/// The figures scripts/plot.py draws into `figures/`, each as .png and .svg.
inline constexpr const char* kFigureNames[] = {"err_vs_pz",    "pz_opt_vs_mass", "membership",
                                               "trajectories", "waveforms",      "heatmap"};

/// Adds every figure file of a run folder to `plan` as an output.
void AddFigureOutputs(IoPlan& plan, const std::string& label, const std::string& dir);

struct PlotOutcome {
  std::vector<std::string> figures;  ///< "figures/err_vs_pz.png", … (each has an .svg beside it)
  std::string matplotlib;            ///< the version that drew them
};

/// Runs scripts/plot.py (found as docs/cli.md says) on a run folder; throws on failure.
PlotOutcome RunPlotScript(const std::string& dir);

struct ReportInputs {
  std::string scenario_yaml;
  const GridJob* table_job = nullptr;
  const TableJob* table = nullptr;
  const TsModel* model = nullptr;
  const ValidateJob* validation = nullptr;
  double fixed_pz = 200.0;
  const PlotOutcome* plots = nullptr;
  std::string command;  ///< the command that reproduces the run
};

/// report.md: the scenario, the tables beside the article's, the fit, the figures, how to reproduce
/// it. No timings, so the same inputs give the same report.
std::string MakeReport(const ReportInputs& in);

}  // namespace tandemtune::cli
