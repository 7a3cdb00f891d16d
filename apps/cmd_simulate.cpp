// `tandemtune scenario`, `simulate` and `bench`: the scenario as YAML (or its schema), one
// closed-loop run with its time series as CSV, its metrics and an integrator summary on the console
// (timeseries.hpp's RunSimulation), and what runs cost (benchmark.hpp: sweep throughput, the
// right-hand side, every integrator's time to accuracy against CVODE; medians of several repeats,
// 1-thread and N-thread runs alternating so that their ratio is measured under the same load).
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/engine/timeseries.hpp"
#include "tandemtune/studies/benchmark.hpp"

namespace tandemtune::cli {

Action RegisterScenarioCommand(CLI::App& app) {
  struct Options {
    std::optional<std::string> scenario, out;
    std::vector<std::string> sets;
    bool schema = false;
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "scenario",
      "Print the scenario as YAML (the embedded default, or --scenario with --set applied)");
  cmd->add_option("--scenario", options->scenario, "Scenario YAML file to start from");
  cmd->add_option("--set", options->sets, "Override one parameter: key=value (repeatable)");
  cmd->add_flag("--schema", options->schema,
                "Print the schema (key, unit, default, range) as Markdown");
  cmd->add_option("--out", options->out, "Write to this file instead of standard output");
  return [options, cmd]() {
    if (!cmd->parsed()) return -1;
    const std::string text = options->schema
                                 ? SchemaMarkdown()
                                 : ScenarioToYaml(LoadScenario(options->scenario, options->sets));
    if (!options->out) {
      std::cout << text;
      return kExitOk;
    }
    CheckFilePlan({{"--scenario", options->scenario}}, {{"--out", options->out}});
    WriteOutput(*options->out, text);
    return kExitOk;
  };
}

Action RegisterSimulateCommand(CLI::App& app) {
  struct Options {
    std::optional<std::string> scenario, mass, pz, integrator, out;
    std::vector<std::string> sets;
    MonteCarloFlags monte_carlo;
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd =
      app.add_subcommand("simulate", "Simulate one closed-loop run and print its metrics");
  cmd->add_option("--scenario", options->scenario,
                  "Scenario YAML file (default: the embedded paper scenario)");
  cmd->add_option("--mass", options->mass, "Payload mass mP [kg] (default 5)");
  cmd->add_option("--pz", options->pz, "Follower vertical gain P_Z [rpm/N] (default 200)");
  cmd->add_option("--integrator", options->integrator,
                  "auto (default: rk4_dense for the paper coupling, CVODE BDF for the physical "
                  "one), rk4_dense (fast, dense output), rk4 (fixed step) or cvode (reference)");
  cmd->add_option("--set", options->sets, "Override one parameter: key=value (repeatable)");
  cmd->add_option("--out", options->out, "Write the time series to this CSV file");
  options->monte_carlo.Register(cmd);
  return [options, cmd]() {
    if (!cmd->parsed()) return -1;
    std::vector<Override> flags;  // after the --sets
    if (options->mass) flags.push_back({"mass", "payload.mass", *options->mass});
    if (options->pz) flags.push_back({"pz", "follower.p_z", *options->pz});
    if (options->integrator) {
      flags.push_back({"integrator", "simulation.integrator", *options->integrator});
    }
    const Scenario scenario =
        LoadScenario(options->scenario, options->sets, options->monte_carlo, flags);
    if (options->out) CheckFilePlan({{"--scenario", options->scenario}}, {{"--out", options->out}});
    // The series goes to a temporary beside --out as the run goes; it replaces --out only when
    // the run has reached its horizon (or diverged: then it says so), never when interrupted.
    const std::string out = options->out && World().root() ? *options->out : "";
    Interruption interruption;
    const SimulationResult r = RunSimulation(scenario, out, interruption.token());
    OrThrow(r.status);
    std::cout << r.report;
    if (r.status.code() == Status::Code::kInterrupted) {
      if (!r.status.message().empty()) std::cerr << "tandemtune: " << r.status.message() << "\n";
      return interruption.exit_code();
    }
    if (!out.empty()) std::cout << fmt::format("wrote {} ({} samples)\n", EchoPath(out), r.rows);
    return r.run.status == RunStatus::kOk ? kExitOk : kExitRunFailed;
  };
}

Action RegisterBenchCommand(CLI::App& app) {
  struct Options {
    std::optional<std::string> threads;
    BenchRequest request;
  };
  auto o = std::make_shared<Options>();
  BenchRequest& r = o->request;
  CLI::App* cmd =
      app.add_subcommand("bench", "Measure sweep throughput, integrator cost and accuracy");
  cmd->add_option("--threads", o->threads,
                  "OpenMP threads for the parallel runs (default: all cores)");
  cmd->add_option("--json", r.json, "Also write the figures as JSON to this file");
  cmd->add_option("--repeats", r.repeats, "Repeats per timing (the median is reported)")
      ->capture_default_str();
  cmd->add_flag("--scaling", r.scaling, "Also measure the cost against grid size and horizon");
  cmd->add_flag("--realistic", r.realistic,
                "Also time the realistic tables of both couplings, batched and one at a time");
  cmd->add_option("--realistic-samples", r.realistic_samples, "Samples of the realistic tables")
      ->capture_default_str();
  cmd->add_option("--masses", r.masses, "Grid masses [kg] (default: the table grid)")
      ->capture_default_str();
  cmd->add_option("--pz", r.pz, "Grid gains [rpm/N] (default: the table grid)")
      ->capture_default_str();
  cmd->add_option("--coupling", r.coupling,
                  "paper (the sweep grid) or physical (one run per law and grip at each of "
                  "--masses, default 5 kg, P_Z from --pz, default 140)")
      ->capture_default_str();
  return [o, cmd]() {
    if (!cmd->parsed()) return -1;
    o->request.threads = ParseThreads(o->threads);
    const BenchPlan plan = PlanBench(o->request);
    Warn(plan.warnings);
    OrThrow(plan.status);
    const BenchResult result = RunBench(plan, Say);
    OrThrow(result.status);
    if (o->request.json) WriteOutput(*o->request.json, result.json);
    return kExitOk;
  };
}

}  // namespace tandemtune::cli
