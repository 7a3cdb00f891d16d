// `tandemtune sweep`, `table` and `validate`: their flags and console output; the work is the
// pipeline's (jobs.hpp). A table is "the best value of the gain G for each value of the scheduling
// variable S": `--by S=RANGE --gain G=RANGE`, with `--masses` and `--pz` the shorthands for the
// article's payload.mass and follower.p_z.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "commands.hpp"
#include "long_run.hpp"
#include "plot_script.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/analyze.hpp"
#include "tandemtune/engine/jobs.hpp"

namespace tandemtune::cli {
namespace {

// The flags `sweep`, `table` and `validate` share.
struct GridFlags {
  std::optional<std::string> scenario, threads, masses, gains, by;
  std::vector<std::string> gain;  ///< --gain, repeatable for a table of several gains
  std::vector<std::string> sets, sweeps;
  std::string out, sweep_out;
  bool fresh = false;
  std::string default_masses = kDefaultMasses;
  std::vector<std::pair<std::string, std::string>> extra_inputs;  ///< (flag, path) read too

  MonteCarloFlags monte_carlo;

  // `with_monte_carlo`: --samples and --seed (not for analyze, which linearises the nominal model).
  void Register(CLI::App* cmd, const std::string& default_out, bool with_sweep,
                bool with_monte_carlo = true) {
    out = default_out;
    cmd->add_option("--scenario", scenario,
                    "Scenario YAML file (default: the embedded paper scenario)");
    cmd->add_option("--masses", masses,
                    "Payload masses [kg]: a:step:b or a,b,c (the scheduling variable; default "
                    "0:0.25:5)");
    cmd->add_option("--pz", gains,
                    "Follower gains P_Z [rpm/N]: a:step:b or a,b,c (default 40:5:210)");
    cmd->add_option("--by", by,
                    "The scheduling variable and its values: key=a:step:b or key=a,b,c");
    cmd->add_option("--gain", gain,
                    "The gain and its grid: key=a:step:b or key=a,b,c (repeatable on table: "
                    "several gains, refined jointly)");
    cmd->add_option("--set", sets, "Override one scenario parameter: key=value (repeatable)");
    if (with_sweep) {
      cmd->add_option(
          "--sweep", sweeps,
          "Sweep another parameter too: key=a:step:b or key=a,b,c (repeatable; inner axes)");
    }
    if (with_monte_carlo) monte_carlo.Register(cmd);
    cmd->add_option("--threads", threads, "OpenMP threads (default: all cores)");
    cmd->add_option("--out", out, "Output CSV file")->capture_default_str();
    cmd->add_flag("--fresh", fresh, "Discard a checkpoint of another run instead of refusing it");
  }

  // Every input is checked here, before any file is touched.
  GridJob Prepare(bool table, int* thread_count, const ParameterInfo* expect_by = nullptr,
                  const ParameterInfo* expect_gain = nullptr,
                  std::vector<const ParameterInfo*> expect_more_gains = {}) const {
    GridJob p;
    std::vector<Override> overrides;
    for (const std::string& s : sets) overrides.push_back(ParseSetOption(s));
    monte_carlo.AddTo(overrides);
    p.base = LoadScenario(scenario, overrides);
    GridRequest request;
    request.by = by;
    request.masses = masses;
    request.gain = gain;
    request.pz = gains;
    request.sweeps = sweeps;
    request.default_masses = default_masses;
    request.table = table;
    request.expect_by = expect_by;
    request.expect_gain = expect_gain;
    request.expect_more_gains = std::move(expect_more_gains);
    request.memory_limit_bytes = kMemoryLimitBytes;
    std::vector<std::string> warnings;
    const std::string problem = MakeRequestedGrid(p.base, request, &p.grid, &warnings);
    for (const std::string& w : warnings) Warn(w);
    if (!problem.empty()) throw InputError(problem);
    *thread_count = ParseThreads(threads);
    IoPlan plan;
    for (const auto& [flag, path] : extra_inputs) plan.AddInput(flag, path);
    if (scenario) plan.AddInput("--scenario", *scenario);
    plan.AddOutput("--out", out);
    plan.AddOutput("--out", out + ".summary.json", "the timing summary of --out");
    plan.AddOutput("--out", out + ".checkpoint", "the checkpoint of --out");
    if (!sweep_out.empty()) plan.AddOutput("--sweep-out", sweep_out);
    CheckPlan(plan);
    return p;
  }
};

// The refinement flags `table` and `validate` share.
void RegisterRefineFlags(CLI::App* cmd, RefineOptions* refine) {
  cmd->add_option("--xtol", refine->xtol_abs, "Refinement tolerance on the gain [its unit]")
      ->capture_default_str();
  cmd->add_option("--ftol", refine->ftol_abs, "Refinement tolerance on the metric [m]; 0 = off")
      ->capture_default_str();
  cmd->add_option("--max-evals", refine->max_evals, "Closed-loop runs per refinement at most")
      ->capture_default_str();
}

}  // namespace

double ParseFixedGain(const ScheduleModel& model, const std::optional<std::string>& text) {
  double fixed = 0.0;
  if (std::string p = tandemtune::ParseFixedGain(model, text, "--fixed", &fixed); !p.empty()) {
    throw InputError(p);
  }
  return fixed;
}

void CheckRefineFlags(const RefineOptions& refine) {
  // The library names the fields (xtol_abs); the CLI spells them as its flags (--xtol).
  if (Status problem = refine.Validate(); !problem.ok()) throw InputError(problem.message());
}

Action RegisterSweepCommand(CLI::App& app) {
  auto flags = std::make_shared<GridFlags>();
  CLI::App* cmd =
      app.add_subcommand("sweep", "Run the closed loop at every (mass, P_Z, ...) grid point");
  flags->Register(cmd, "sweep.csv", true);
  return [flags, cmd]() {
    if (!cmd->parsed()) return -1;
    int threads = 1;
    const GridJob job = flags->Prepare(false, &threads);
    JobRunner runner;
    FileStore store;
    runner.Open(store, flags->out, SweepJobKey(job), flags->fresh, SweepJobRecords(job));
    const SweepJobResult r = RunSweepJob(job, store, runner.Context(threads));
    if (const int code = runner.Finish(r.summary, store); code >= 0) return code;
    WriteOutput(flags->out, r.csv);
    WriteOutput(flags->out + ".summary.json", JobSummaryJson("sweep", job, threads, r.summary));
    store.Remove();
    std::cout << fmt::format(
        "sweep: {} points ({} resumed) in {:.3f} s with {} threads; wrote {}\n", job.grid.size(),
        r.summary.resumed_points, r.summary.wall_s, threads, EchoPath(flags->out));
    return kExitOk;
  };
}

Action RegisterTableCommand(CLI::App& app) {
  auto flags = std::make_shared<GridFlags>();
  auto refine = std::make_shared<RefineOptions>();
  CLI::App* cmd = app.add_subcommand(
      "table",
      "The adaptation table: the best gain per value of the scheduling variable (the article's "
      "Table 2: P_Z per payload mass), grid and NLopt-refined");
  flags->Register(cmd, "table.csv", false);
  RegisterRefineFlags(cmd, refine.get());
  cmd->add_option("--sweep-out", flags->sweep_out,
                  "Also write the sweep of the same runs to this CSV (the columns of `sweep`)");
  return [flags, refine, cmd]() {
    if (!cmd->parsed()) return -1;
    int threads = 1;
    const GridJob job = flags->Prepare(true, &threads);
    CheckRefineFlags(*refine);
    JobRunner runner;
    FileStore store;
    runner.Open(store, flags->out, TableJobKey(job, *refine), flags->fresh, TableJobRecords(job));
    const TableJobResult r = RunTableJob(job, *refine, store, runner.Context(threads));
    if (const int code = runner.Finish(r.summary, store); code >= 0) return code;
    if (!flags->sweep_out.empty()) WriteOutput(flags->sweep_out, r.sweep_csv);
    WriteOutput(flags->out, r.csv);
    WriteOutput(flags->out + ".summary.json", JobSummaryJson("table", job, threads, r.summary));
    store.Remove();
    // "21 masses x 35 gains" for the article's table, "6 masses x 13 follower.d_z values" else;
    // a table of several gains names each.
    const SweepAxis& s = job.grid.axes()[0];
    const bool several = job.grid.axes().size() > 2;
    std::string gains;
    for (std::size_t a = 1; a < job.grid.axes().size(); ++a) {
      const SweepAxis& g = job.grid.axes()[a];
      gains += fmt::format(" x {} {}", g.values.size(),
                           g.param->key == "follower.p_z" && !several
                               ? std::string("gains")
                               : fmt::format("{} values", g.param->key));
    }
    std::cout << fmt::format(
        "table: {} {}{} ({} points resumed) and {} refinement runs in {:.3f} s with {} "
        "threads; wrote {}\n",
        s.values.size(),
        s.param->key == "payload.mass" ? std::string("masses")
                                       : fmt::format("{} values", s.param->key),
        gains, r.summary.resumed_points, r.summary.refine_evals, r.summary.wall_s, threads,
        EchoPath(flags->out));
    return kExitOk;
  };
}

Action RegisterAnalyzeCommand(CLI::App& app) {
  auto flags = std::make_shared<GridFlags>();
  auto tolerance = std::make_shared<double>(1e-4);
  auto figure = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "analyze",
      "Linearise the closed loop at hover at every grid point: its eigenvalues' summary");
  flags->Register(cmd, "analyze.csv", true, false);
  cmd->add_option("--tolerance", *tolerance,
                  "Eigenvalues with |lambda| below this are neutral modes, counted apart [1/s]")
      ->capture_default_str();
  cmd->add_option("--figure", *figure, "Also draw the stability map into this PNG (and its .svg)");
  return [flags, tolerance, figure, cmd]() {
    if (!cmd->parsed()) return -1;
    if (!(*tolerance > 0.0) || !std::isfinite(*tolerance)) {
      throw InputError(fmt::format("--tolerance: must be a positive number (got {})", *tolerance));
    }
    if (!figure->empty()) {
      if (!figure->ends_with(".png")) {
        throw InputError(fmt::format("--figure: must end in .png (got '{}')", EchoPath(*figure)));
      }
      IoPlan plan;
      plan.AddInput("--out", flags->out);
      plan.AddOutput("--figure", *figure);
      plan.AddOutput("--figure", figure->substr(0, figure->size() - 4) + ".svg", "its .svg");
      CheckPlan(plan);
    }
    int threads = 1;
    const GridJob job = flags->Prepare(false, &threads);
    Progress progress;
    progress.Begin("analyze", job.grid.size(), 0, "points");
    const auto start = std::chrono::steady_clock::now();
    const std::vector<ModeSummary> modes = AnalyzeGrid(job.base, job.grid, *tolerance, threads,
                                                       [&](std::size_t) { progress.Advance(); });
    progress.End();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    WriteOutput(flags->out, AnalyzeCsv(job.grid, modes));
    const GridStability stability = Summarize(modes);
    std::cout << fmt::format(
        "analyze: {} points of {} states in {:.3f} s with {} threads: {} stable{}, right-most "
        "real part {:.4g} 1/s at worst; wrote {}\n",
        job.grid.size(), modes.empty() ? 0 : modes[0].states, wall, threads, stability.stable,
        stability.untrusted > 0
            ? fmt::format(", {} untrusted (a degenerate linearisation: see the csv)",
                          stability.untrusted)
            : "",
        stability.worst_real, EchoPath(flags->out));
    if (!figure->empty()) {
      DrawStabilityMap({flags->out}, *figure);
      std::cout << fmt::format("analyze: drew {}\n", EchoPath(*figure));
    }
    return kExitOk;
  };
}

Action RegisterValidateCommand(CLI::App& app) {
  auto flags = std::make_shared<GridFlags>();
  auto refine = std::make_shared<RefineOptions>();
  auto model_path = std::make_shared<std::string>();
  auto fixed_text = std::make_shared<std::optional<std::string>>();
  CLI::App* cmd = app.add_subcommand(
      "validate",
      "Closed loop with the schedule against a fixed gain and the per-value optimum (Table 3)");
  cmd->add_option("--model", *model_path, "Model file from tandemtune fit")->required();
  cmd->add_option("--fixed,--fixed-pz", *fixed_text,
                  "The fixed gain to compare with, in the gain's unit (default 200 rpm/N for P_Z)");
  flags->Register(cmd, "validate.csv", false);
  RegisterRefineFlags(cmd, refine.get());
  return [flags, refine, model_path, fixed_text, cmd]() {
    if (!cmd->parsed()) return -1;
    const std::string model_text = ReadInput("--model", *model_path, kModelInput);
    const ScheduleSet set = ParseModelSet(*model_path, model_text);
    const ScheduleModel& model = set.gains.front();
    ValidateOptions options;
    options.fixed = ParseFixedGain(model, *fixed_text);  // also checks the model's keys
    const ParameterInfo* by = FindParameter(model.input_key);
    const ParameterInfo* gain = FindParameter(model.output_key);
    CheckRefineFlags(*refine);
    options.refine = *refine;
    options.values_label = flags->by ? "--by" : "--masses";
    flags->extra_inputs = {{"--model", *model_path}};
    flags->default_masses = DefaultValidationRange(model.domain_min, model.domain_max);
    std::vector<const ParameterInfo*> more_gains;  // a schedule of several gains
    for (std::size_t k = 1; k < set.gains.size(); ++k) {
      more_gains.push_back(FindParameter(set.gains[k].output_key));
    }
    int threads = 1;
    const GridJob job = flags->Prepare(true, &threads, by, gain, more_gains);
    // A model fitted for another scenario flies a schedule tuned for other vehicles.
    if (std::string w = DesignPointWarning(model, job.base, "--scenario"); !w.empty()) Warn(w);
    JobRunner runner;
    FileStore store;
    runner.Open(store, flags->out, ValidateJobKey(job, model_text, options), flags->fresh,
                ValidateJobRecords(job));
    std::string error;
    const ValidateJobResult r =
        RunValidateJob(job, set, options, store, runner.Context(threads), &error);
    if (!error.empty()) throw InputError(fmt::format("{}: {}", EchoPath(*model_path), error));
    if (const int code = runner.Finish(r.summary, store); code >= 0) return code;
    WriteOutput(flags->out, r.csv);
    WriteOutput(flags->out + ".summary.json",
                JobSummaryJson("validate", job, threads, r.summary, &r.acceptance));
    store.Remove();
    const std::vector<double>& values = job.grid.axes()[0].values;
    std::cout << fmt::format(
        "validate: {} {} from {} to {} {} in {:.3f} s with {} threads; wrote {}\n{}", values.size(),
        by->key == "payload.mass" ? "masses" : "values", values.front(), values.back(), by->unit,
        r.summary.wall_s, threads, EchoPath(flags->out), r.verdict);
    return r.acceptance.passed ? kExitOk : kExitNotAccepted;
  };
}

}  // namespace tandemtune::cli
