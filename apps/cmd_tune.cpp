// `tandemtune tune-schedule`: the flags, files and output of the studies library's
// RunTuneScheduleJob (each schedule form fitted to a table, tuned end to end on the closed loop,
// compared at held-out masses: docs/optimize.md, "Tuning the schedule itself").
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/studies/tune_schedule.hpp"

namespace tandemtune::cli {

Action RegisterTuneScheduleCommand(CLI::App& app) {
  struct Options {
    TuneScheduleJob job;  // the flags that are its fields
    std::string out = "out/tune", forms = "ts,analytic,poly:2,lut:3";
    std::optional<std::string> scenario, design, validate, threads;
    std::vector<std::string> sets;
    bool no_figures = false;
    MonteCarloFlags monte_carlo;
  };
  auto o = std::make_shared<Options>();
  TuneScheduleJob& job = o->job;
  CLI::App* cmd = app.add_subcommand(
      "tune-schedule",
      "Fit each schedule form to a table, tune it end to end on the closed loop, compare them");
  o->monte_carlo.Register(cmd);
  cmd->add_option("--table", job.table_file,
                  "The adaptation table the two-stage schedules are fitted to")
      ->required();
  cmd->add_option("--scenario", o->scenario,
                  "Scenario YAML file the table was tuned for (default: the embedded scenario)");
  cmd->add_option("--set", o->sets, "Override one scenario parameter: key=value (repeatable)");
  cmd->add_option("--forms", o->forms, "The forms to compare: ts, analytic, poly:N, lut:N")
      ->capture_default_str();
  cmd->add_flag("--no-figures", o->no_figures, "Write no figures (no matplotlib needed)");
  cmd->add_option("--design-masses", o->design,
                  "Masses whose summed objective is minimised [kg] (default: the table's)");
  cmd->add_option("--validate-masses", o->validate,
                  "Held-out masses [kg] (default: midway between the design masses)");
  cmd->add_option("--gains", job.gains,
                  "Gain grid of the per-mass optimum at the held-out masses (default 40:10:210 "
                  "for P_Z)");
  cmd->add_option("--rules", job.rules, "Rules of the TS form")->capture_default_str();
  cmd->add_option("--max-evals", job.max_evals,
                  "Evaluations of the summed objective per form (each one run per design mass)")
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "OpenMP threads (default: all cores)");
  cmd->add_option("--out", o->out, "Output folder (created if missing)")->capture_default_str();
  return [o, cmd]() {
    if (!cmd->parsed()) return -1;
    TuneScheduleJob& job = o->job;
    job.scenario = LoadScenario(o->scenario, o->sets, o->monte_carlo);
    job.scenario_file = o->scenario.value_or("");
    const int threads = ParseThreads(o->threads);
    OrThrow(ParseFormList(o->forms, &job.forms));
    job.table_text = ReadInput("--table", job.table_file, kTableInput);
    if (o->design) job.design_masses = ParseAxisFlag("--design-masses", "payload.mass", *o->design);
    if (o->validate) {
      job.validate_masses = ParseAxisFlag("--validate-masses", "payload.mass", *o->validate);
    }
    OrThrow(job.Validate());
    const std::string dir =
        CheckFolderPlan({{"--table", job.table_file}, {"--scenario", o->scenario}}, o->out,
                        TuneScheduleFiles(job.forms), o->no_figures, kTuneFigureNames);
    OutputFolder folder(o->out);  // removed again unless the job ends with results
    JobRunner runner;
    job.context = runner.Context(threads);
    job.on_progress = [](const std::string& line) { std::cout << line << "\n" << std::flush; };
    const TuneScheduleJobResult r = RunTuneScheduleJob(job);
    for (const std::string& w : r.warnings) Warn(w);
    if (int code = StoppedExit(r.status, "tune-schedule", runner.interruption); code >= 0) {
      return code;
    }
    folder.Keep();
    WriteFiles(dir, r.files);
    const DrawnFigures figures = DrawOrSay("tune_plot.py", dir, o->no_figures);
    WriteFiles(dir, {{"report.md", r.Report(figures.problem)}});
    std::cout << r.Summary(figures.problem)
              << fmt::format("wrote {} files in {}\n", r.files.size() + 1 + figures.figures.size(),
                             EchoPath(o->out));
    return kExitOk;
  };
}

}  // namespace tandemtune::cli
