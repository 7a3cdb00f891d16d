// `tandemtune run`: the whole pipeline in one command into one folder (run_request.hpp: the
// request, its checks and files; run_folder.hpp and study.hpp: the work). And `tandemtune plot`,
// the figures of such a folder (or of a folder made step by step; figures.hpp's WritePlotData).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "tandemtune/core/composition.hpp"
#include "tandemtune/studies/run_request.hpp"

namespace tandemtune::cli {
Action RegisterPlotCommand(CLI::App& app) {
  auto o = std::make_shared<PlotRequest>();
  CLI::App* cmd = app.add_subcommand(
      "plot", "Draw the figures of a run folder (with --model, write their data first)");
  cmd->add_option("--dir", o->dir, "The folder: sweep.csv and table.csv, and what run writes")
      ->required();
  cmd->add_option("--model", o->model,
                  "Write the figures' data first, from this model (and --scenario): the schedule "
                  "curve, the membership functions, the waveforms");
  cmd->add_option("--scenario", o->scenario, "With --model: the scenario of the runs");
  cmd->add_option("--set", o->sets, "With --model: override one scenario parameter");
  cmd->add_option("--fixed,--fixed-pz", o->fixed,
                  "With --model: the fixed gain of the waveforms, in the gain's unit (default 200 "
                  "rpm/N for P_Z)");
  return [o, cmd]() {
    if (!cmd->parsed()) return -1;
    {
      Interruption interruption;  // while the time series are written
      const Status status = WritePlotData(*o, interruption.token());
      if (status.code() == Status::Code::kInterrupted) {
        std::cerr << "tandemtune: " << status.message() << "\n";
        return interruption.exit_code();
      }
      OrThrow(status);
    }
    for (const std::string& f : RunFolderScript("plot.py", o->dir).figures)
      std::cout << fmt::format("wrote {}/{}\n", EchoPath(o->dir), f);
    return kExitOk;
  };
}

Action RegisterRunCommand(CLI::App& app) {
  struct Options {
    std::optional<std::string> scenario, threads;
    std::vector<std::string> sets;
    RunRequest request;
    MonteCarloFlags monte_carlo;
  };
  auto o = std::make_shared<Options>();
  RunRequest& r = o->request;
  r.out = "out/paper";
  CLI::App* cmd = app.add_subcommand(
      "run", "The whole pipeline: sweep, table, fit, export, validate, figures and report.md");
  o->monte_carlo.Register(cmd);
  cmd->add_option("--scenario", o->scenario,
                  "Scenario YAML file (default: the embedded paper scenario)");
  cmd->add_option("--set", o->sets, "Override one scenario parameter: key=value (repeatable)");
  cmd->add_option("--out", r.out, "Output folder (created if missing)")->capture_default_str();
  cmd->add_option("--masses", r.masses, "Table masses [kg] (0.25:0.25:5 on the physical coupling)")
      ->capture_default_str();
  cmd->add_option("--pz", r.pz, "Table gains P_Z [rpm/N]")->capture_default_str();
  cmd->add_option("--gain", r.gain,
                  "A further gain tuned jointly with P_Z, and its grid: key=a:step:b or key=a,b,c "
                  "(repeatable)");
  cmd->add_option("--validate-masses", r.validate_masses,
                  "Validation masses [kg] (default: 50 steps over the table's masses)");
  cmd->add_option("--fixed-pz", r.fixed_pz, "The fixed gain to compare with [rpm/N]")
      ->capture_default_str();
  cmd->add_option("--rules", r.rules, "Rules of the TS schedule")->capture_default_str();
  cmd->add_flag("--keep-at-bound", r.keep_at_bound,
                "Fit the rows whose optimum is at the end of the gain range too");
  cmd->add_option("--threads", o->threads, "OpenMP threads (default: all cores)");
  cmd->add_flag("--fresh", r.fresh, "Discard checkpoints of another run instead of refusing them");
  cmd->add_option("--laws", r.laws,
                  fmt::format("The study of the physical coupling (docs/physical.md): these "
                              "follower laws ({}), one run each per grip, side by side",
                              fmt::join(FollowerLawNames(), ", ")))
      ->delimiter(',');
  cmd->add_option("--grips", r.grips, "With --laws: these grips (pin, rigid; default both)")
      ->delimiter(',');
  return [o, cmd]() {
    if (!cmd->parsed()) return -1;
    // Every input is checked, and every file the run writes, before anything is written.
    RunRequest& request = o->request;
    request.scenario = LoadScenario(o->scenario, o->sets, o->monte_carlo);
    request.scenario_path = o->scenario.value_or("");
    const int threads = ParseThreads(o->threads);
    RunPlan plan = PlanRun(request);
    Warn(plan.warnings);
    OrThrow(plan.status);
    plan.options.run.spellings = &CliSpellings();  // report.md spells the fields as flags
    IoPlan files;
    OrThrow(PlanRunOutputs(request, &files));
    OrThrow(files.Check());
    OutputFolder(request.out).Keep();
    JobRunner runner;
    RunFolderHooks hooks;
    hooks.on_stage = Say;
    hooks.on_warning = [](const std::string& line) { Warn(line); };
    hooks.draw = [](const std::string& d) { return DrawOrSay("plot.py", d); };
    const RunOutcome r =
        RunPlanned(plan, request.out, runner.Context(threads), hooks,
                   [](const std::string& d) { return DrawOrSay("study_plot.py", d); });
    if (r.status.code() == Status::Code::kInterrupted) return runner.Stopped(r.status);
    OrThrow(r.status);
    std::cout << r.report;
    return r.accepted ? kExitOk : kExitNotAccepted;
  };
}

}  // namespace tandemtune::cli
