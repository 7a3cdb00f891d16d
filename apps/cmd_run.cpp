// `tandemtune run`: the whole pipeline in one command into one folder (run_request.hpp: the
// request, its checks and files; run_folder.hpp and study.hpp: the work). And `tandemtune plot`,
// the figures of such a folder (or of a folder made step by step).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "commands.hpp"
#include "long_run.hpp"
#include "plot_script.hpp"
#include "tandemtune/core/composition.hpp"
#include "tandemtune/studies/run_request.hpp"

namespace tandemtune::cli {
Action RegisterPlotCommand(CLI::App& app) {
  struct Options {
    std::string dir;
    std::optional<std::string> model, scenario, fixed;
    std::vector<std::string> sets;
  };
  auto o = std::make_shared<Options>();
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
    if (!std::filesystem::is_directory(o->dir)) {
      throw InputError(fmt::format("--dir: {} is not a folder", EchoPath(o->dir)));
    }
    if (!o->model && (o->scenario || !o->sets.empty() || o->fixed)) {
      throw InputError("--scenario, --set and --fixed go with --model");
    }
    IoPlan plan;
    std::optional<ScheduleSet> model;
    std::optional<Scenario> scenario;
    FigureData data;
    if (o->model) {
      model = ParseModelSet(*o->model, ReadInput("--model", *o->model, kModelInput));
      scenario = LoadScenario(o->scenario, o->sets);
      OrThrow(ParseFixedGain(model->gains.front(), o->fixed, &data.fixed));
      data.model = &model->gains.front();
      if (model->gains.size() > 1) data.set = &*model;
      data.scenario = &*scenario;
      plan.AddInput("--model", *o->model);
      if (o->scenario) plan.AddInput("--scenario", *o->scenario);
    }
    if (std::string p = PlanFigures(o->dir, "--dir", o->model ? &data : nullptr, &plan);
        !p.empty()) {
      throw InputError(fmt::format("--dir: {}; run `tandemtune run`, or give --model", p));
    }
    CheckPlan(plan);
    if (o->model) {
      Interruption interruption;
      bool stopped = false;
      if (std::string p = WriteFigureData(data, o->dir, interruption.token(), &stopped);
          !p.empty()) {
        throw std::runtime_error(p);
      }
      if (stopped) {
        std::cerr << "tandemtune: interrupted while writing the time series\n";
        return interruption.exit_code();
      }
    }
    for (const std::string& f : RunPlotScript(o->dir).figures)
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
    RunFolderOptions& run = plan.options.run;
    run.spellings = &CliSpellings();
    IoPlan files;
    OrThrow(PlanRunOutputs(request, &files));
    CheckPlan(files);
    CreateOutputFolder(request.out);
    JobRunner runner;
    RunFolderHooks hooks;
    hooks.on_stage = [](const std::string& line) { std::cout << line << "\n" << std::flush; };
    hooks.on_warning = [](const std::string& line) { Warn(line); };
    hooks.draw = [](const std::string& d) { return DrawOrSay(RunPlotScript, d); };
    // An interrupted run or study says how far it got; the rerun resumes.
    const auto finish = [&](const Status& status, const std::string& done, int code) {
      if (status.code() != Status::Code::kInterrupted) {
        OrThrow(status);
        std::cout << done;
        return code;
      }
      if (World().root()) {
        std::cerr << fmt::format("tandemtune: {}: run the same command again to resume\n",
                                 status.message());
      }
      return runner.interruption.exit_code();
    };
    if (plan.study) {
      const StudySummary s =
          RunStudy(plan.options, request.out, runner.Context(threads), hooks,
                   [](const std::string& d) { return DrawOrSay(RunStudyPlotScript, d); });
      return finish(s.status, StudyDoneText(s, request.out), kExitOk);
    }
    const RunFolderSummary s = RunFolder(run, request.out, runner.Context(threads), hooks);
    return finish(s.status, RunDoneText(s, request.out),
                  s.validation.acceptance.passed ? kExitOk : kExitNotAccepted);
  };
}

}  // namespace tandemtune::cli
