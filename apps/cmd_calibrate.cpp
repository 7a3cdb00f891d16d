// `tandemtune calibrate`: the flags, files and output of the studies library's RunCalibrationJob:
// the scenario's unknown parameters fitted to measured tables and flight logs
// (docs/calibration.md).
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/ulog.hpp"
#include "tandemtune/studies/calibrate.hpp"

namespace tandemtune::cli {

Action RegisterCalibrateCommand(CLI::App& app) {
  struct Options {
    CalibrationJob job;  // the flags that are its fields
    std::vector<std::string> targets, params, sets, noise;
    std::optional<std::string> scenario, threads, ulog_map, window;
    std::string out = "out/calibrate", gains = "40:5:210";
    bool no_figures = false;
    MonteCarloFlags monte_carlo;
  };
  auto o = std::make_shared<Options>();
  CalibrationOptions& search = o->job.options;
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "Fit the scenario's unknown parameters to measured tables or flight logs");
  o->monte_carlo.Register(cmd);
  cmd->add_option("--target", o->targets,
                  "KIND=FILE[@WEIGHT], KIND sweep, table or timeseries (repeatable)")
      ->required();
  cmd->add_option("--param", o->params, "KEY=LO:HI or KEY=LO:HI:log (repeatable)")->required();
  cmd->add_option("--noise", o->noise,
                  "SIGNAL=SIGMA: a time-series signal's noise standard deviation in its unit, "
                  "given instead of estimated (repeatable; docs/calibration.md)");
  cmd->add_option("--window", o->window,
                  "T0:T1: fit the flight log's [T0, T1] seconds, the run starting there "
                  "(manoeuvre.log_start = T0, simulation.horizon = T1 - T0)");
  cmd->add_option("--ulog-map", o->ulog_map,
                  "CSV signal,topic,instance,field,scale,offset: how a timeseries target's PX4 "
                  "ULog (a file ending in .ulg) gives simulate's signals (docs/calibration.md)");
  cmd->add_option("--scenario", o->scenario, "Scenario YAML file (default: the embedded one)");
  cmd->add_option("--set", o->sets, "Override one scenario parameter: key=value (repeatable)");
  cmd->add_option("--starts", search.starts, "Starts: the scenario's values, then a Halton design")
      ->capture_default_str();
  cmd->add_option("--max-iterations", search.max_iterations,
                  "Levenberg-Marquardt iterations per start")
      ->capture_default_str();
  cmd->add_option("--step", search.step,
                  "Central-difference step in the parameters' [0, 1] coordinates")
      ->capture_default_str();
  cmd->add_option("--gains", o->gains, "Gain grid of a table target's nested optimum")
      ->capture_default_str();
  cmd->add_flag("--no-figures", o->no_figures, "Write no figures (no matplotlib needed)");
  cmd->add_option("--threads", o->threads, "OpenMP threads (default: all cores)");
  cmd->add_option("--out", o->out, "Output folder (created if missing)")->capture_default_str();
  return [o, cmd]() {
    if (!cmd->parsed()) return -1;
    CalibrationJob& job = o->job;
    CalibrationOptions& options = job.options;
    std::vector<Override> window;
    if (o->window) OrThrow(ParseCalibrationWindow(*o->window, &window));
    job.scenario = LoadScenario(o->scenario, o->sets, o->monte_carlo, window);
    const int threads = ParseThreads(o->threads);
    OrThrow(options.ValidateSearch());  // before any file is read
    for (const std::string& text : o->params) {
      ThrowIfProblem("--param ", ParseCalibrationParam(text, &options.params.emplace_back()));
    }
    for (const std::string& text : o->noise) {
      OrThrow(ParseSignalNoise(text, &options.noise.emplace_back()));
    }
    FlagPaths inputs = {{"--scenario", o->scenario}, {"--ulog-map", o->ulog_map}};
    std::vector<ULogSignal> mapping;
    if (o->ulog_map) {
      OrThrow(ParseULogMapping(*o->ulog_map,
                               ReadInput("--ulog-map", *o->ulog_map, kULogMappingInput), &mapping));
    }
    for (const std::string& text : o->targets) {
      TargetSpec t;
      OrThrow(ParseTargetSpec(text, &t));
      std::string content;
      if (t.kind == TargetKind::kTimeSeries && IsULogFile(t.file)) {
        // A PX4 flight log: its mapped fields as the time series a CSV target would hold.
        if (!o->ulog_map) {
          throw InputError(
              fmt::format("--target {}: a ULog log needs --ulog-map (the CSV that "
                          "maps its topics' fields to the signals)",
                          EchoPath(t.file)));
        }
        OrThrow(ULogTargetText(t.file, ReadInput("--target", t.file, kULogInput), *o->ulog_map,
                               mapping, &content));
      } else {
        content = ReadInput("--target", t.file, kTargetInput);
      }
      OrThrow(ParseCalibrationTarget(t.kind, t.file, content, t.weight, job.scenario,
                                     &options.targets.emplace_back()));
      inputs.emplace_back("--target", t.file);
    }
    options.table_gains = ParseAxisFlag("--gains", "follower.p_z", o->gains);
    OrThrow(job.Validate());
    const std::string dir = CheckFolderPlan(
        inputs, o->out,
        {"calibrated.yaml", "report.md", "residuals.csv", "autocorrelation.csv", "profile.csv"},
        o->no_figures, kCalibrationFigureNames);
    // Created now, so that an unwritable place is refused before the work; removed again when the
    // work ends without results.
    OutputFolder folder(o->out);
    JobRunner runner;
    job.context = runner.Context(threads);
    const CalibrationJobResult r = RunCalibrationJob(job);
    if (int code = StoppedExit(r.status, "calibrate", runner.interruption); code >= 0) return code;
    folder.Keep();
    WriteFiles(dir, r.files);
    const DrawnFigures figures = DrawOrSay("calibration_plot.py", dir, o->no_figures);
    WriteFiles(dir, {{"report.md", CalibrationReport(job.scenario, options, r.calibration,
                                                     figures.figures, figures.problem)}});
    for (const std::string& line : r.console) std::cout << line << "\n";
    for (const std::string& w : r.warnings) Warn(w);
    std::cout << fmt::format("cost {:.6g} -> {:.6g}; wrote {}/calibrated.yaml and report.md\n",
                             r.calibration.initial_cost, r.calibration.cost, EchoPath(o->out));
    return kExitOk;
  };
}

}  // namespace tandemtune::cli
