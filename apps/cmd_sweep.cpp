// `tandemtune sweep`, `table`, `validate` and `analyze`: their flags and console output; the work,
// the grid and the lines they print are the pipeline's (grid_request.hpp, jobs.hpp, analyze.hpp).
// A table is "the best value of the gain G for each value of the scheduling variable S":
// `--by S=RANGE --gain G=RANGE`, with `--masses` and `--pz` the shorthands for the article's
// payload.mass and follower.p_z.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "commands.hpp"
#include "long_run.hpp"
#include "plot_script.hpp"
#include "tandemtune/engine/analyze.hpp"
#include "tandemtune/engine/jobs.hpp"

namespace tandemtune::cli {
namespace {

// The flags `sweep`, `table`, `validate` and `analyze` share, the grid's straight into its request.
struct GridFlags {
  std::optional<std::string> scenario, threads;
  GridRequest grid;
  std::vector<std::string> sets;
  std::string out, sweep_out;
  bool fresh = false;
  MonteCarloFlags monte_carlo;
  RefineOptions refine;  ///< table and validate

  // `with_monte_carlo`: --samples and --seed (not for analyze, which linearises the nominal model).
  void Register(CLI::App* cmd, const std::string& default_out, bool with_sweep,
                bool with_monte_carlo = true) {
    out = default_out;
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
    cmd->add_option("--out", out, "Output CSV file")->capture_default_str();
    cmd->add_flag("--fresh", fresh, "Discard a checkpoint of another run instead of refusing it");
  }

  // The refinement flags `table` and `validate` share.
  void RegisterRefine(CLI::App* cmd) {
    cmd->add_option("--xtol", refine.xtol_abs, "Refinement tolerance on the gain [its unit]")
        ->capture_default_str();
    cmd->add_option("--ftol", refine.ftol_abs, "Refinement tolerance on the metric [m]; 0 = off")
        ->capture_default_str();
    cmd->add_option("--max-evals", refine.max_evals, "Closed-loop runs per refinement at most")
        ->capture_default_str();
  }

  // Every input is checked here, before any file is touched: the job, and its thread count.
  int Prepare(GridJob* job, const std::string& model = "") const {
    job->base = LoadScenario(scenario, sets, monte_carlo);
    std::vector<std::string> warnings;
    const Status status = MakeRequestedGrid(job->base, grid, &job->grid, &warnings);
    Warn(warnings);
    OrThrow(status);
    const int thread_count = ParseThreads(threads);
    IoPlan plan;
    if (!model.empty()) plan.AddInput("--model", model);
    if (scenario) plan.AddInput("--scenario", *scenario);
    AddJobOutputs(plan, out);
    if (!sweep_out.empty()) plan.AddOutput("--sweep-out", sweep_out);
    CheckPlan(plan);
    return thread_count;
  }

  // A finished job's files and its line; its checkpoint goes.
  void Done(const char* command, const GridJob& job, int threads, const JobSummary& summary,
            FileStore& store, const std::string& csv,
            const AcceptanceSummary* acceptance = nullptr) const {
    WriteOutput(out, csv);
    WriteOutput(out + ".summary.json", JobSummaryJson(command, job, threads, summary, acceptance));
    store.Remove();
    std::cout << JobDoneLine(command, job, threads, summary, out);
  }
};

}  // namespace

Action RegisterSweepCommand(CLI::App& app) {
  auto flags = std::make_shared<GridFlags>();
  CLI::App* cmd =
      app.add_subcommand("sweep", "Run the closed loop at every (mass, P_Z, ...) grid point");
  flags->Register(cmd, "sweep.csv", true);
  return [flags, cmd]() {
    if (!cmd->parsed()) return -1;
    GridJob job;
    const int threads = flags->Prepare(&job);
    JobRunner runner;
    FileStore store;
    runner.Open(store, flags->out, SweepJobKey(job), flags->fresh, SweepJobRecords(job));
    const SweepJobResult r = RunSweepJob(job, store, runner.Context(threads));
    if (const int code = runner.Finish(r.summary, store); code >= 0) return code;
    flags->Done("sweep", job, threads, r.summary, store, r.csv);
    return kExitOk;
  };
}

Action RegisterTableCommand(CLI::App& app) {
  auto flags = std::make_shared<GridFlags>();
  flags->grid.table = true;
  CLI::App* cmd = app.add_subcommand(
      "table",
      "The adaptation table: the best gain per value of the scheduling variable (the article's "
      "Table 2: P_Z per payload mass), grid and NLopt-refined");
  flags->Register(cmd, "table.csv", false);
  flags->RegisterRefine(cmd);
  cmd->add_option("--sweep-out", flags->sweep_out,
                  "Also write the sweep of the same runs to this CSV (the columns of `sweep`)");
  return [flags, cmd]() {
    if (!cmd->parsed()) return -1;
    GridJob job;
    const int threads = flags->Prepare(&job);
    OrThrow(flags->refine.Validate());  // fields: xtol_abs is --xtol
    JobRunner runner;
    FileStore store;
    runner.Open(store, flags->out, TableJobKey(job, flags->refine), flags->fresh,
                TableJobRecords(job));
    const TableJobResult r = RunTableJob(job, flags->refine, store, runner.Context(threads));
    if (const int code = runner.Finish(r.summary, store); code >= 0) return code;
    if (!flags->sweep_out.empty()) WriteOutput(flags->sweep_out, r.sweep_csv);
    flags->Done("table", job, threads, r.summary, store, r.csv);
    return kExitOk;
  };
}

Action RegisterAnalyzeCommand(CLI::App& app) {
  auto flags = std::make_shared<GridFlags>();
  auto options = std::make_shared<AnalyzeOptions>();
  auto figure = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "analyze",
      "Linearise the closed loop at hover at every grid point: its eigenvalues' summary");
  flags->Register(cmd, "analyze.csv", true, false);
  cmd->add_option("--tolerance", options->tolerance,
                  "Eigenvalues with |lambda| below this are neutral modes, counted apart [1/s]")
      ->capture_default_str();
  cmd->add_option("--figure", *figure, "Also draw the stability map into this PNG (and its .svg)");
  return [flags, options, figure, cmd]() {
    if (!cmd->parsed()) return -1;
    OrThrow(options->Validate());
    if (!figure->empty()) {
      IoPlan plan;
      OrThrow(PlanStabilityMap(*figure, flags->out, &plan));
      CheckPlan(plan);
    }
    GridJob job;
    const int threads = flags->Prepare(&job);
    Progress progress;
    JobContext context;
    context.threads = threads;
    context.progress = &progress;
    const AnalyzeJobResult r = RunAnalyzeJob(job, *options, context);
    WriteOutput(flags->out, r.csv);
    std::cout << AnalyzeDoneLine(job, r, threads, flags->out);
    if (!figure->empty()) {
      DrawStabilityMap({flags->out}, *figure);
      std::cout << fmt::format("analyze: drew {}\n", EchoPath(*figure));
    }
    return kExitOk;
  };
}

Action RegisterValidateCommand(CLI::App& app) {
  auto flags = std::make_shared<GridFlags>();
  flags->grid.table = true;
  auto model_path = std::make_shared<std::string>();
  auto fixed_text = std::make_shared<std::optional<std::string>>();
  CLI::App* cmd = app.add_subcommand(
      "validate",
      "Closed loop with the schedule against a fixed gain and the per-value optimum (Table 3)");
  cmd->add_option("--model", *model_path, "Model file from tandemtune fit")->required();
  cmd->add_option("--fixed,--fixed-pz", *fixed_text,
                  "The fixed gain to compare with, in the gain's unit (default 200 rpm/N for P_Z)");
  flags->Register(cmd, "validate.csv", false);
  flags->RegisterRefine(cmd);
  return [flags, model_path, fixed_text, cmd]() {
    if (!cmd->parsed()) return -1;
    const std::string model_text = ReadInput("--model", *model_path, kModelInput);
    const ScheduleSet set = ParseModelSet(*model_path, model_text);
    const ScheduleModel& model = set.gains.front();
    ValidateOptions options;
    OrThrow(ParseFixedGain(model, *fixed_text, &options.fixed));  // also checks the model's keys
    OrThrow(flags->refine.Validate());
    options.refine = flags->refine;
    options.values_label = flags->grid.by ? "--by" : "--masses";
    GridRequest& grid = flags->grid;
    grid.expect_by = FindParameter(model.input_key);
    grid.expect_gain = FindParameter(model.output_key);
    grid.default_masses = DefaultValidationRange(model.domain_min, model.domain_max);
    for (std::size_t k = 1; k < set.gains.size(); ++k) {  // a schedule of several gains
      grid.expect_more_gains.push_back(FindParameter(set.gains[k].output_key));
    }
    GridJob job;
    const int threads = flags->Prepare(&job, *model_path);
    // A model fitted for another scenario flies a schedule tuned for other vehicles.
    if (std::string w = DesignPointWarning(model, job.base); !w.empty()) Warn(w);
    JobRunner runner;
    FileStore store;
    runner.Open(store, flags->out, ValidateJobKey(job, model_text, options), flags->fresh,
                ValidateJobRecords(job));
    std::string error;
    const ValidateJobResult r =
        RunValidateJob(job, set, options, store, runner.Context(threads), &error);
    if (!error.empty()) throw InputError(fmt::format("{}: {}", EchoPath(*model_path), error));
    if (const int code = runner.Finish(r.summary, store); code >= 0) return code;
    flags->Done("validate", job, threads, r.summary, store, r.csv, &r.acceptance);
    std::cout << r.verdict;
    return r.acceptance.passed ? kExitOk : kExitNotAccepted;
  };
}

}  // namespace tandemtune::cli
