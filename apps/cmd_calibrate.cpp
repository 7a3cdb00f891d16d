// `tandemtune calibrate`: the scenario's unknown parameters fitted to measured sweep tables,
// adaptation tables and flight logs (docs/calibration.md).
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "commands.hpp"
#include "long_run.hpp"
#include "plot_script.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/studies/calibrate.hpp"

namespace tandemtune::cli {
namespace {

namespace fs = std::filesystem;

// "KIND=FILE[@WEIGHT]".
CalibrationTarget ParseTargetFlag(const std::string& text, const Scenario& scenario) {
  const std::size_t eq = text.find('=');
  const std::string kind = text.substr(0, eq);
  TargetKind k = TargetKind::kSweep;
  if (kind == "sweep") {
    k = TargetKind::kSweep;
  } else if (kind == "table") {
    k = TargetKind::kTable;
  } else if (kind == "timeseries") {
    k = TargetKind::kTimeSeries;
  } else {
    throw InputError(fmt::format(
        "--target: expected sweep=FILE, table=FILE or timeseries=FILE[@WEIGHT] (got '{}')",
        Echo(text)));
  }
  std::string file = eq == std::string::npos ? "" : text.substr(eq + 1);
  double weight = 1.0;
  if (const std::size_t at = file.rfind('@'); at != std::string::npos) {
    const std::string w = file.substr(at + 1);
    char* end = nullptr;
    weight = std::strtod(w.c_str(), &end);
    if (w.empty() || *end != '\0') {
      throw InputError(
          fmt::format("--target {}: the weight must be a number (got '{}')", kind, Echo(w)));
    }
    if (std::string e = CheckCalibrationWeight(weight); !e.empty()) {
      throw InputError(fmt::format("--target {}: the weight {}", kind, e));
    }
    file = file.substr(0, at);
  }
  if (file.empty()) throw InputError(fmt::format("--target {}: empty path", kind));
  const std::string content = ReadInput("--target", file, kTargetInput);
  CalibrationTarget target;
  if (std::string p = ParseCalibrationTarget(k, file, content, weight, scenario, &target);
      !p.empty()) {
    throw InputError(p);
  }
  return target;
}

}  // namespace

Action RegisterCalibrateCommand(CLI::App& app) {
  struct Options {
    std::vector<std::string> targets, params, sets;
    std::optional<std::string> scenario, threads;
    std::string out = "out/calibrate", gains = "40:5:210";
    int starts = 4, max_iterations = 50;
    double step = 1e-3;
    bool no_figures = false;
    MonteCarloFlags monte_carlo;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "Fit the scenario's unknown parameters to measured tables or flight logs");
  o->monte_carlo.Register(cmd);
  cmd->add_option("--target", o->targets,
                  "KIND=FILE[@WEIGHT], KIND sweep, table or timeseries (repeatable)")
      ->required();
  cmd->add_option("--param", o->params, "KEY=LO:HI or KEY=LO:HI:log (repeatable)")->required();
  cmd->add_option("--scenario", o->scenario, "Scenario YAML file (default: the embedded one)");
  cmd->add_option("--set", o->sets, "Override one scenario parameter: key=value (repeatable)");
  cmd->add_option("--starts", o->starts, "Starts: the scenario's values, then a Halton design")
      ->capture_default_str();
  cmd->add_option("--max-iterations", o->max_iterations, "Levenberg-Marquardt iterations per start")
      ->capture_default_str();
  cmd->add_option("--step", o->step,
                  "Central-difference step in the parameters' [0, 1] coordinates")
      ->capture_default_str();
  cmd->add_option("--gains", o->gains, "Gain grid of a table target's nested optimum")
      ->capture_default_str();
  cmd->add_flag("--no-figures", o->no_figures, "Write no figures (no matplotlib needed)");
  cmd->add_option("--threads", o->threads, "OpenMP threads (default: all cores)");
  cmd->add_option("--out", o->out, "Output folder (created if missing)")->capture_default_str();
  return [o, cmd]() {
    if (!cmd->parsed()) return -1;
    const Scenario scenario = LoadScenario(o->scenario, o->sets, o->monte_carlo);
    const int threads = ParseThreads(o->threads);
    CalibrationOptions options;
    options.starts = o->starts;
    options.max_iterations = o->max_iterations;
    options.step = o->step;
    if (std::string p = options.ValidateSearch(); !p.empty()) {  // the fields, as flags
      throw InputError(p);
    }
    for (const std::string& text : o->params) {
      CalibrationParam p;
      if (std::string e = ParseCalibrationParam(text, &p); !e.empty()) {
        throw InputError("--param " + e);
      }
      for (const CalibrationParam& q : options.params) {
        if (q.param == p.param)
          throw InputError(fmt::format("--param: {} is given twice", p.param->key));
      }
      options.params.push_back(p);
    }
    for (const std::string& text : o->targets)
      options.targets.push_back(ParseTargetFlag(text, scenario));
    options.table_gains = ParseAxisFlag("--gains", "follower.p_z", o->gains);
    IoPlan plan;
    if (o->scenario) plan.AddInput("--scenario", *o->scenario);
    for (const CalibrationTarget& t : options.targets) plan.AddInput("--target", t.file);
    const fs::path dir = CheckOutputFolder(
        o->out, {"calibrated.yaml", "report.md", "residuals.csv", "profile.csv"}, plan);
    std::error_code ec;
    if (!o->no_figures && fs::is_directory(dir, ec)) {
      AddFigureOutputs(plan, "--out", dir.string(), kCalibrationFigureNames);
    }
    CheckPlan(plan);
    // Created now, so that an unwritable place is refused before the work; removed again when the
    // work ends without results.
    OutputFolder folder(o->out);
    JobRunner runner;
    const CalibrationResult r = Calibrate(scenario, options, runner.Context(threads));
    if (!r.error.empty()) throw InputError(r.error);
    if (r.interrupted) {
      std::cerr << "tandemtune: calibrate interrupted; nothing written\n";
      return runner.interruption.exit_code();
    }
    folder.Keep();
    WriteOutput((dir / "calibrated.yaml").string(), ScenarioToYaml(r.calibrated));
    WriteOutput((dir / "residuals.csv").string(), ResidualsCsv(options, r));
    WriteOutput((dir / "profile.csv").string(), ProfileCsv(options, r));
    DrawnFigures figures;
    if (!o->no_figures) figures = DrawOrSay(RunCalibrationPlotScript, dir.string());
    WriteOutput((dir / "report.md").string(),
                CalibrationReport(scenario, options, r, figures.figures, figures.problem));
    for (std::size_t j = 0; j < options.params.size(); ++j) {
      std::cout << fmt::format("{:<32} {:.6g} {} {}\n", options.params[j].param->key, r.estimate[j],
                               std::isnan(r.standard_error[j])
                                   ? std::string("(no standard error)")
                                   : fmt::format("± {:.3g}", r.standard_error[j]),
                               options.params[j].param->unit);
    }
    if (!r.uncertainty.empty()) std::cout << r.uncertainty << "\n";
    for (std::size_t k = 0; k < options.targets.size(); ++k) {
      std::cout << fmt::format("RMS {:<10} {:.6g}  ({})\n", ToString(options.targets[k].kind),
                               r.per_target_rms[k], EchoPath(options.targets[k].file));
    }
    if (!r.failures.empty()) {
      Warn(fmt::format(
          "{} evaluation{} at the estimate failed (the first: {}); left out of the "
          "statistics, listed in report.md",
          r.failures.size(), r.failures.size() == 1 ? "" : "s", r.failures.front().why));
    }
    for (const std::string& line : r.identifiability) std::cout << line << "\n";
    std::cout << fmt::format("cost {:.6g} -> {:.6g}; wrote {}/calibrated.yaml and report.md\n",
                             r.initial_cost, r.cost, EchoPath(o->out));
    return kExitOk;
  };
}

}  // namespace tandemtune::cli
