// The figures of a run folder: the data they are drawn from (written by `run`, or by `plot` from a
// model and a scenario), and the scripts that draw them (scripts/plot.py and its siblings).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/status.hpp"
#include "tandemtune/core/stop.hpp"
#include "tandemtune/engine/file_io.hpp"
#include "tandemtune/fit/schedule_model.hpp"

namespace tandemtune {

/// The figures scripts/plot.py draws into `figures/`, each as .png and .svg.
inline constexpr const char* kFigureNames[] = {
    "err_vs_pz", "pz_opt_vs_mass", "membership",     "trajectories",     "waveforms",
    "heatmap",   "robust_fan",     "robust_optimum", "robust_validation"};

/// The figures scripts/study_plot.py draws into a study's `figures/`, each as .png and .svg.
inline constexpr const char* kStudyFigureNames[] = {"stability_map", "err_vs_pz", "optimum_vs_mass",
                                                    "waveforms"};
/// The figures scripts/calibration_plot.py draws into a calibration's `figures/`, each as .png and
/// .svg.
inline constexpr const char* kCalibrationFigureNames[] = {"profile", "fit"};
/// The figure scripts/tune_plot.py draws into a tune-schedule folder's `figures/`.
inline constexpr const char* kTuneFigureNames[] = {"comparison"};
/// The figures scripts/sil_plot.py draws into a sil folder's `figures/`.
inline constexpr const char* kSilFigureNames[] = {"sil", "rate_cost"};

/// Adds every figure file of a folder to `plan` as an output: by default plot.py's, else `names`'.
/// Each is then a regular file or absent, and no input, before any work (file_io.hpp).
void AddFigureOutputs(IoPlan& plan, const std::string& label, const std::string& dir);
void AddFigureOutputs(IoPlan& plan, const std::string& label, const std::string& dir,
                      std::span<const char* const> names);

/// What the figures need beyond sweep.csv and table.csv: the scenario of the runs, the model, and
/// the fixed gain the waveforms compare with [the gain's unit].
struct FigureData {
  const Scenario* scenario = nullptr;
  const ScheduleModel* model = nullptr;
  double fixed = 200.0;
  /// A schedule of several gains whose first is *model, or null: its further gains are flown
  /// with the schedule in every time series (at the scenario's values with the fixed gain), and
  /// plot.json names their sweep columns ("further_gains") so that the figures over the gain take,
  /// at each (value, gain), the best over them.
  const ScheduleSet* set = nullptr;
};

/// The values of the waveform figures: the article's (4, 4.5, 5 kg) when the model's domain ends at
/// 5, else half, three quarters and all of its upper end.
std::vector<double> WaveformMasses(const ScheduleModel& model);

/// The plan of drawing a folder's figures (`label` names the folder in messages): its inputs,
/// the figures, and with `data` the figure data written first. Ok, or invalid with what is missing
/// ("<dir> has no table.csv").
Status PlanFigures(const std::string& dir, const std::string& label, const FigureData* data,
                   IoPlan* plan);

/// The files WriteFigureData writes (names inside the folder).
std::vector<std::string> FigureDataFiles(const FigureData& data);

/// Writes, atomically: schedule_curve.csv (the schedule against its input, with P* when it
/// schedules follower.p_z on payload.mass), membership.csv, the time series of the waveform values
/// with the fixed gain and the schedule (timeseries_<v>kg_<kind>.csv, timeseries_<v>_<kind>.csv
/// for another variable), plot.json (what the figures' labels say and which columns hold what:
/// the tuning metric, the two axes, whether this is the article's run) and, for the article's own
/// run only (its scenario, P_Z scheduled on the payload mass), its Tables 1–3
/// (article_table*.csv). With Monte Carlo, robust_fan.csv: Err_z against time at the heaviest
/// waveform value with the schedule, nominal and the samples' 5, 25, 50, 75 and 95 % quantiles
/// (each sample's schedule at the mass it is told). Ok, failed with the disk's complaint, or
/// invalid when the model's keys are no scenario keys; *stopped is set when `stop` ended a time
/// series (nothing more is written then).
Status WriteFigureData(const FigureData& data, const std::string& dir, StopToken stop,
                       bool* stopped);

/// The figures a plotting program drew into a folder, for the report.
struct DrawnFigures {
  std::vector<std::string> figures;  ///< "figures/err_vs_pz.png", … (each has an .svg beside it)
  std::string matplotlib;            ///< the version that drew them
  /// "" or why no figure was drawn (matplotlib missing, the script failed): the results stand,
  /// the report says so.
  std::string problem;
};

/// `plot` as a front end is given it: the folder whose figures are drawn again and, to write their
/// data first, a model with the scenario of its runs and the fixed gain of its waveforms.
struct PlotRequest {
  std::string dir;                      ///< field dir
  std::optional<std::string> model;     ///< the model file (field model)
  std::optional<std::string> scenario;  ///< its scenario's file (field scenario); with the model
  std::vector<std::string> sets;        ///< "key=value" overrides of it (field set); with the model
  std::optional<std::string> fixed;     ///< the fixed gain's text (field fixed); with the model
};
/// Every input of `request` checked, alone, together and as files (PlanFigures), before the figure
/// data is written into the folder when a model is given (WriteFigureData). Interrupted when `stop`
/// ended a time series; Failed: the disk's complaint.
Status WritePlotData(const PlotRequest& request, StopToken stop);

/// What a plotting script drew (RunFigureScript).
struct FigureScriptResult {
  /// Invalid: the script refused an input (its "error: " line, exit code 2); Failed: it could not
  /// be started or failed otherwise (its last line, a Python exception's type and message).
  Status status;
  DrawnFigures figures;  ///< the "figures/…" lines it printed, and plot.py's matplotlib version
};

/// Runs `scripts/SCRIPT` with `args` by /usr/bin/python3 (else python3 on PATH) with an argument
/// vector, never a shell. The script is $TANDEMTUNE_PLOT_SCRIPT for plot.py, else beside the
/// installed executable (`PREFIX/share/tandemtune/SCRIPT`), else the source tree's scripts/.
FigureScriptResult RunFigureScript(std::string_view script, const std::vector<std::string>& args);

/// A figure script's outputs, `png` and its .svg, in `plan` under `field`: invalid unless `png`
/// ends in .png (field `field`).
Status PlanFigure(const std::string& png, std::string_view field, IoPlan* plan);

}  // namespace tandemtune
