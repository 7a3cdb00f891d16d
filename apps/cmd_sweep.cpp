// `tandemtune sweep`, `table` and `validate`: their flags and console output; the
// work is in jobs.cpp.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "commands.hpp"
#include "distributed.hpp"
#include "jobs.hpp"
#include "long_run.hpp"
#include "sweep_stage.hpp"
#include "tandemtune/scenario_yaml.hpp"
#include "tandemtune/text.hpp"

namespace tandemtune::cli {
namespace {

// The flags `sweep` and `table` share.
struct GridFlags {
  std::optional<std::string> scenario, threads;
  std::string masses = kDefaultMasses, gains = kDefaultGains;
  std::vector<std::string> sets, sweeps;
  std::string out;
  bool fresh = false;
  std::vector<std::pair<std::string, std::string>> extra_inputs;  ///< (flag, path) read too
  std::string sweep_out;  ///< table: also the sweep's CSV ("" = none)
  bool masses_given = false;

  void Register(CLI::App* cmd, const std::string& default_out, bool with_sweep,
                const char* default_masses = kDefaultMasses) {
    out = default_out;
    masses = default_masses;
    cmd->add_option("--scenario", scenario,
                    "Scenario YAML file (default: the embedded paper scenario)");
    cmd->add_option("--masses", masses, "Payload masses [kg]: a:step:b or a,b,c")
        ->capture_default_str()
        ->each([this](const std::string&) { masses_given = true; });
    cmd->add_option("--pz", gains, "Follower gains P_Z [rpm/N]: a:step:b or a,b,c")
        ->capture_default_str();
    cmd->add_option("--set", sets, "Override one scenario parameter: key=value (repeatable)");
    if (with_sweep) {
      cmd->add_option(
          "--sweep", sweeps,
          "Sweep another parameter too: key=a:step:b or key=a,b,c (repeatable; inner axes)");
    }
    cmd->add_option("--threads", threads, "OpenMP threads (default: all cores)");
    cmd->add_option("--out", out, "Output CSV file")->capture_default_str();
    cmd->add_flag("--fresh", fresh, "Discard a checkpoint of another run instead of refusing it");
  }

  using Prepared = GridJob;

  // Every input is checked here, before any file is touched.
  Prepared Prepare(bool table) const {
    Prepared p;
    std::vector<Override> overrides;
    for (const std::string& s : sets) overrides.push_back(ParseSetOption(s));
    p.base = LoadScenario(scenario, overrides);
    std::vector<double> m = ParseAxisFlag("--masses", "payload.mass", masses);
    std::vector<double> g = ParseAxisFlag("--pz", "follower.p_z", gains);
    std::string problem;
    if (table) {
      problem = MakeTableGrid(std::move(m), std::move(g), &p.grid);
    } else {
      problem = p.grid.AddAxis({FindParameter("payload.mass"), std::move(m)});
      if (problem.empty()) problem = p.grid.AddAxis({FindParameter("follower.p_z"), std::move(g)});
    }
    if (!problem.empty()) throw InputError(problem);
    for (const std::string& s : sweeps) {
      const std::size_t eq = s.find('=');
      if (eq == std::string::npos || eq == 0) {
        throw InputError(fmt::format("--sweep: expected key=values, got '{}'", Echo(s)));
      }
      const std::string key = s.substr(0, eq);
      const ParameterInfo* param = FindParameter(key);
      if (param == nullptr) {
        throw InputError(fmt::format("--sweep {}: unknown parameter", Echo(key)));
      }
      if (key == "payload.mass" || key == "follower.p_z") {
        throw InputError(
            fmt::format("--sweep {}: use {}", key, key == "payload.mass" ? "--masses" : "--pz"));
      }
      std::vector<double> values = ParseAxisFlag("--sweep " + key, key, s.substr(eq + 1));
      problem = p.grid.AddAxis({param, std::move(values)});
      if (!problem.empty()) throw InputError(fmt::format("--sweep {}", problem));
    }
    CheckMemory("grid", JobMemoryBytes(p.grid.size()));
    problem = p.grid.ValidatePoints(p.base);
    if (!problem.empty()) throw InputError(fmt::format("grid: {}", problem));
    p.threads = ParseThreads(threads);
    IoPlan plan;
    for (const auto& [flag, path] : extra_inputs) plan.AddInput(flag, path);
    if (scenario) plan.AddInput("--scenario", *scenario);
    AddJobOutputs(plan, "--out", out);
    if (!sweep_out.empty()) plan.AddOutput("--sweep-out", sweep_out);
    CheckPlan(plan);
    return p;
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
    const GridJob job = flags->Prepare(false);
    Interruption interruption;
    const SweepJob r = RunSweepJob(job, flags->out, flags->fresh, interruption);
    if (r.interrupted) return r.exit_code;
    std::cout << fmt::format(
        "sweep: {} points ({} resumed) in {:.3f} s with {} threads; wrote {}\n", job.grid.size(),
        r.stage.resumed, r.wall_s, job.threads, flags->out);
    return kExitOk;
  };
}

// The refinement flags `table` and `validate` share.
void RegisterRefineFlags(CLI::App* cmd, RefineOptions* refine) {
  cmd->add_option("--xtol", refine->xtol_abs, "Refinement tolerance on P_Z [rpm/N]")
      ->capture_default_str();
  cmd->add_option("--ftol", refine->ftol_abs, "Refinement tolerance on the metric [m]; 0 = off")
      ->capture_default_str();
  cmd->add_option("--max-evals", refine->max_evals, "Closed-loop runs per refinement at most")
      ->capture_default_str();
}

Action RegisterTableCommand(CLI::App& app) {
  auto flags = std::make_shared<GridFlags>();
  auto refine = std::make_shared<RefineOptions>();
  CLI::App* cmd = app.add_subcommand(
      "table",
      "The adaptation table: best P_Z per mass, grid and NLopt-refined (the article's Table 2)");
  flags->Register(cmd, "table.csv", false);
  RegisterRefineFlags(cmd, refine.get());
  cmd->add_option("--sweep-out", flags->sweep_out,
                  "Also write the sweep of the same runs to this CSV (the columns of `sweep`)");
  return [flags, refine, cmd]() {
    if (!cmd->parsed()) return -1;
    const GridJob job = flags->Prepare(true);
    CheckRefineFlags(*refine);
    Interruption interruption;
    const TableJob r =
        RunTableJob(job, *refine, flags->out, flags->sweep_out, flags->fresh, interruption);
    if (r.interrupted) return r.exit_code;
    long evals = 0;
    for (const TableRow& row : r.refined.rows) evals += row.evals;
    std::cout << fmt::format(
        "table: {} masses x {} gains ({} points resumed) and {} refinement runs in {:.3f} s with "
        "{} "
        "threads; wrote {}\n",
        job.grid.axes()[0].values.size(), job.grid.axes()[1].values.size(), r.sweep.resumed, evals,
        r.wall_s, job.threads, flags->out);
    return kExitOk;
  };
}

Action RegisterValidateCommand(CLI::App& app) {
  auto flags = std::make_shared<GridFlags>();
  auto refine = std::make_shared<RefineOptions>();
  auto model_path = std::make_shared<std::string>();
  auto fixed_text = std::make_shared<std::string>("200");
  CLI::App* cmd = app.add_subcommand(
      "validate",
      "Closed loop with the schedule against a fixed gain and the per-mass optimum (Table 3)");
  cmd->add_option("--model", *model_path, "Model file from tandemtune fit")->required();
  cmd->add_option("--fixed-pz", *fixed_text, "The fixed gain to compare with [rpm/N]")
      ->capture_default_str();
  flags->Register(cmd, "validate.csv", false, "(50 steps over the model's domain)");
  RegisterRefineFlags(cmd, refine.get());
  return [flags, refine, model_path, fixed_text, cmd]() {
    if (!cmd->parsed()) return -1;
    const std::string model_text = ReadInput("--model", *model_path, kModelBytes, "a model file");
    const TsModel model = ParseModel(*model_path, model_text);
    double fixed = 0.0;
    if (std::string p = ParseValue(*FindParameter("follower.p_z"), *fixed_text, &fixed);
        !p.empty()) {
      throw InputError(fmt::format("--fixed-pz: {}", p));
    }
    CheckRefineFlags(*refine);
    flags->extra_inputs = {{"--model", *model_path}};
    if (!flags->masses_given) {
      flags->masses = DefaultValidationMasses(model.domain_min, model.domain_max);
    }
    const GridJob job = flags->Prepare(true);
    // A model fitted for another scenario flies a schedule tuned for other vehicles.
    const TsProvenance& fitted_for = model.provenance;
    if (!fitted_for.scenario_hash.empty() && fitted_for.scenario_hash != ScenarioHash(job.base) &&
        GetWorld().root()) {
      std::cerr << fmt::format(
          "tandemtune: warning: --scenario: differs from the scenario the model was fitted for "
          "({}, hash {}); this validates the schedule off its design point\n",
          Echo(fitted_for.scenario_file), fitted_for.scenario_hash);
    }
    Interruption interruption;
    const ValidateJob r = RunValidateJob(job, model, model_text, fixed, *refine, flags->out,
                                         flags->fresh, interruption);
    if (r.interrupted) return r.exit_code;
    const std::vector<double>& masses = job.grid.axes()[0].values;
    std::cout << fmt::format(
        "validate: {} masses from {} to {} kg in {:.3f} s with {} threads; wrote {}\n{}",
        masses.size(), masses.front(), masses.back(), r.wall_s, job.threads, flags->out, r.verdict);
    return kExitOk;
  };
}

}  // namespace tandemtune::cli
