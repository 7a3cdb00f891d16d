// `tandemtune sweep`, `table`, `validate` and `analyze`: their flags and console output; the work,
// the grid, the files and the lines they print are the pipeline's (grid_request.hpp, jobs.hpp,
// analyze.hpp). A table is "the best value of the gain G for each value of the scheduling variable
// S": `--by S=RANGE --gain G=RANGE`, with `--masses` and `--pz` the shorthands for the article's
// payload.mass and follower.p_z.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "tandemtune/engine/analyze.hpp"
#include "tandemtune/engine/fit_schedule.hpp"
#include "tandemtune/engine/jobs.hpp"
#include "tandemtune/studies/figures.hpp"

namespace tandemtune::cli {
namespace {

// The flags `sweep`, `table`, `validate` and `analyze` share, straight into the grid's request and
// the command's.
struct GridFlags {
  std::optional<std::string> scenario, threads;
  std::vector<std::string> sets;
  MonteCarloFlags monte_carlo;
  GridRequest grid;
  GridCommand command;

  // `with_monte_carlo`: --samples and --seed (not for analyze, which linearises the nominal model).
  void Register(CLI::App* cmd, const std::string& name, bool with_sweep,
                bool with_monte_carlo = true) {
    command.out = name + ".csv";
    cmd->add_option("--scenario", scenario,
                    "Scenario YAML file (default: the embedded paper scenario)");
    cmd->add_option("--masses", grid.masses,
                    "Payload masses [kg]: a:step:b or a,b,c (the scheduling variable; default "
                    "0:0.25:5)");
    cmd->add_option("--pz", grid.pz,
                    "Follower gains P_Z [rpm/N]: a:step:b or a,b,c (default 40:5:210)");
    cmd->add_option("--by", grid.by,
                    "The scheduling variable and its values: key=a:step:b or key=a,b,c");
    cmd->add_option("--gain", grid.gain,
                    "The gain and its grid: key=a:step:b or key=a,b,c (repeatable on table: "
                    "several gains, refined jointly)");
    cmd->add_option("--set", sets, "Override one scenario parameter: key=value (repeatable)");
    if (with_sweep) {
      cmd->add_option(
          "--sweep", grid.sweeps,
          "Sweep another parameter too: key=a:step:b or key=a,b,c (repeatable; inner axes)");
    }
    if (with_monte_carlo) monte_carlo.Register(cmd);
    cmd->add_option("--threads", threads, "OpenMP threads (default: all cores)");
    cmd->add_option("--out", command.out, "Output CSV file")->capture_default_str();
    cmd->add_flag("--fresh", command.fresh,
                  "Discard a checkpoint of another run instead of refusing it");
  }

  // The refinement flags `table` and `validate` share.
  void RegisterRefine(CLI::App* cmd) {
    RefineOptions& refine = command.refine;
    cmd->add_option("--xtol", refine.xtol_abs, "Refinement tolerance on the gain [its unit]")
        ->capture_default_str();
    cmd->add_option("--ftol", refine.ftol_abs, "Refinement tolerance on the metric [m]; 0 = off")
        ->capture_default_str();
    cmd->add_option("--max-evals", refine.max_evals, "Closed-loop runs per refinement at most")
        ->capture_default_str();
  }

  // Every input is checked here, before any file is touched: the job, and its thread count.
  int Prepare() {
    GridJob& job = command.job;
    job.base = LoadScenario(scenario, sets, monte_carlo);
    std::vector<std::string> warnings;
    const Status status = MakeRequestedGrid(job.base, grid, &job.grid, &warnings);
    Warn(warnings);
    OrThrow(status);
    const int thread_count = ParseThreads(threads);
    IoPlan plan;
    if (command.set != nullptr) plan.AddInput("--model", command.model);
    if (scenario) plan.AddInput("--scenario", *scenario);
    AddOutputs(command, plan);
    OrThrow(plan.Check());
    return thread_count;
  }

  // The job with its checkpoint beside --out; once it is done, its files, then its lines.
  int Run(int threads) const {
    JobRunner runner;
    FileStore store;
    const GridCommandResult r = RunGridCommand(command, store, runner.Context(threads));
    if (r.status.code() != Status::Code::kInterrupted) OrThrow(r.status);
    Warn(r.summary.warnings);
    if (!r.status.ok()) return runner.Stopped(r.status);
    for (const auto& [path, text] : r.files) WriteOutput(path, text);
    store.Remove();
    std::cout << r.report;
    return r.accepted ? kExitOk : kExitNotAccepted;
  }
};

}  // namespace

Action RegisterSweepCommand(CLI::App& app) {
  auto flags = std::make_shared<GridFlags>();
  CLI::App* cmd =
      app.add_subcommand("sweep", "Run the closed loop at every (mass, P_Z, ...) grid point");
  flags->Register(cmd, "sweep", true);
  return [flags, cmd]() {
    if (!cmd->parsed()) return -1;
    return flags->Run(flags->Prepare());
  };
}

Action RegisterTableCommand(CLI::App& app) {
  auto flags = std::make_shared<GridFlags>();
  flags->grid.table = true;
  flags->command.kind = GridCommand::Kind::kTable;
  CLI::App* cmd = app.add_subcommand(
      "table",
      "The adaptation table: the best gain per value of the scheduling variable (the article's "
      "Table 2: P_Z per payload mass), grid and NLopt-refined");
  flags->Register(cmd, "table", false);
  flags->RegisterRefine(cmd);
  cmd->add_option("--sweep-out", flags->command.sweep_out,
                  "Also write the sweep of the same runs to this CSV (the columns of `sweep`)");
  return [flags, cmd]() {
    if (!cmd->parsed()) return -1;
    const int threads = flags->Prepare();
    OrThrow(flags->command.refine.Validate());  // fields: xtol_abs is --xtol
    return flags->Run(threads);
  };
}

Action RegisterAnalyzeCommand(CLI::App& app) {
  auto flags = std::make_shared<GridFlags>();
  auto options = std::make_shared<AnalyzeOptions>();
  auto figure = std::make_shared<std::string>();
  auto bode_out = std::make_shared<std::string>("bode.csv");
  auto bode_figure = std::make_shared<std::string>();
  auto linear_out = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "analyze",
      "Linearise the closed loop at hover at every grid point: its eigenvalues' summary, a loop's "
      "margins, a frequency response, the loops for Octave");
  flags->Register(cmd, "analyze", true, false);
  cmd->add_option("--tolerance", options->tolerance,
                  "Eigenvalues with |lambda| below this are neutral modes, counted apart [1/s]")
      ->capture_default_str();
  cmd->add_option("--margins", options->margins,
                  "Break this loop and add its margins to --out: follower_z, follower_x, "
                  "follower_y or leader_z (docs/analysis.md)");
  cmd->add_option(
      "--bode", options->bode,
      "A frequency response at every point, INPUT:OUTPUT (e.g. reference_z:err_z, "
      "force_z:err_z, wind_x:err_z) or open:LOOP (the broken loop's L), into --bode-out");
  cmd->add_option("--frequencies", options->frequencies,
                  "Its frequencies, W_MIN:W_MAX:POINTS, logarithmically spaced [rad/s]")
      ->capture_default_str();
  cmd->add_option("--bode-out", *bode_out, "The frequency response's CSV")->capture_default_str();
  cmd->add_option("--bode-figure", *bode_figure,
                  "Also draw the frequency response into this PNG (and its .svg)");
  cmd->add_option("--linear-out", *linear_out,
                  "Also write every point's linearised loop (A, B, C, D with their names) as a "
                  "script Octave and MATLAB run (.m)");
  cmd->add_option("--figure", *figure,
                  "Also draw the stability map (with --margins: the margins' map) into this PNG "
                  "(and its .svg)");
  return [=]() {
    if (!cmd->parsed()) return -1;
    if (!bode_figure->empty() && options->bode.empty()) {
      throw InputError("--bode-figure: needs --bode (the response to draw)");
    }
    if (!linear_out->empty() && !linear_out->ends_with(".m")) {
      throw InputError(
          fmt::format("--linear-out: must end in .m (got '{}')", EchoPath(*linear_out)));
    }
    options->keep_systems = !linear_out->empty();
    OrThrow(options->Validate());
    const std::string& out = flags->command.out;
    IoPlan plan;
    plan.AddOutput(Field("out"), out);
    if (!options->bode.empty()) plan.AddOutput(Field("bode_out"), *bode_out);
    if (!linear_out->empty()) plan.AddOutput(Field("linear_out"), *linear_out);
    if (!figure->empty()) OrThrow(PlanFigure(*figure, "figure", &plan));
    if (!bode_figure->empty()) OrThrow(PlanFigure(*bode_figure, "bode_figure", &plan));
    OrThrow(plan.Check());
    const int threads = flags->Prepare();
    OrThrow(options->CheckAgainst(flags->command.job.base));
    Progress progress;
    JobContext context;
    context.threads = threads;
    context.progress = &progress;
    const AnalyzeJobResult r = RunAnalyzeJob(flags->command.job, *options, context);
    WriteOutput(out, r.csv);
    if (!options->bode.empty()) WriteOutput(*bode_out, r.response_csv);
    if (!linear_out->empty())
      WriteOutput(*linear_out, OctaveLoops(flags->command.job.grid, r.systems));
    std::cout << AnalyzeDoneLine(flags->command.job, r, threads, out);
    if (!options->bode.empty()) {
      std::cout << fmt::format(
          "analyze: {} frequencies from {:g} to {:g} rad/s at {} points; wrote {}\n",
          r.frequencies.size(), r.frequencies.front(), r.frequencies.back(),
          flags->command.job.grid.size(), EchoPath(*bode_out));
    }
    if (!linear_out->empty()) {
      std::cout << fmt::format("analyze: wrote {} (the linearised loops for Octave)\n",
                               EchoPath(*linear_out));
    }
    if (!figure->empty()) {
      const char* script = options->margins.empty() ? "stability_map.py" : "margins_map.py";
      if (World().root()) OrThrow(RunFigureScript(script, {*figure, out}).status);
      std::cout << fmt::format("analyze: drew {}\n", EchoPath(*figure));
    }
    if (!bode_figure->empty()) {
      if (World().root())
        OrThrow(RunFigureScript("bode_plot.py", {*bode_figure, *bode_out}).status);
      std::cout << fmt::format("analyze: drew {}\n", EchoPath(*bode_figure));
    }
    return kExitOk;
  };
}

Action RegisterValidateCommand(CLI::App& app) {
  auto flags = std::make_shared<GridFlags>();
  auto set = std::make_shared<ScheduleSet>();
  auto fixed_text = std::make_shared<std::optional<std::string>>();
  GridCommand& validate = flags->command;
  validate.kind = GridCommand::Kind::kValidate;
  CLI::App* cmd = app.add_subcommand(
      "validate",
      "Closed loop with the schedule against a fixed gain and the per-value optimum (Table 3)");
  cmd->add_option("--model", validate.model, "Model file from tandemtune fit")->required();
  cmd->add_option("--fixed,--fixed-pz", *fixed_text,
                  "The fixed gain to compare with, in the gain's unit (default 200 rpm/N for P_Z)");
  flags->Register(cmd, "validate", false);
  flags->RegisterRefine(cmd);
  return [flags, set, fixed_text, cmd]() {
    if (!cmd->parsed()) return -1;
    GridCommand& validate = flags->command;
    validate.model_text = ReadInput("--model", validate.model, kModelInput);
    *set = ParseModelSet(validate.model, validate.model_text);
    validate.set = set.get();
    // The fixed gain, the model's keys and the grid they expect.
    OrThrow(PrepareValidation(*set, *fixed_text, &flags->grid, &validate.validate));
    OrThrow(validate.refine.Validate());
    validate.validate.values_label = flags->grid.by ? "--by" : "--masses";
    const int threads = flags->Prepare();
    // A model fitted for another scenario flies a schedule tuned for other vehicles.
    if (std::string w = DesignPointWarning(set->gains.front(), validate.job.base); !w.empty()) {
      Warn(w);
    }
    return flags->Run(threads);
  };
}

}  // namespace tandemtune::cli
