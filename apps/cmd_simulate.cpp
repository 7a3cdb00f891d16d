// `tandemtune simulate`: one closed-loop run; the time series as CSV, the metrics and an integrator
// summary on the console.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "commands.hpp"
#include "long_run.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/core/uncertainty.hpp"
#include "tandemtune/engine/timeseries.hpp"
#include "tandemtune/optimize/sweep.hpp"

namespace tandemtune::cli {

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
    std::vector<Override> overrides;
    for (const std::string& s : options->sets) overrides.push_back(ParseSetOption(s));
    if (options->mass) overrides.push_back({"--mass", "payload.mass", *options->mass});
    if (options->pz) overrides.push_back({"--pz", "follower.p_z", *options->pz});
    if (options->integrator) {
      overrides.push_back({"--integrator", "simulation.integrator", *options->integrator});
    }
    options->monte_carlo.AddTo(overrides);
    const Scenario scenario = LoadScenario(options->scenario, overrides);
    if (options->out) {
      IoPlan plan;
      if (options->scenario) plan.AddInput("--scenario", *options->scenario);
      plan.AddOutput("--out", *options->out);
      CheckPlan(plan);
    }

    // The series goes to a temporary beside --out as the run goes; it replaces --out only when
    // the run has reached its horizon (or diverged: then it says so), never when interrupted.
    const std::string out = options->out && World().root() ? *options->out : "";
    Interruption interruption;
    Status problem;
    std::size_t rows = 0;
    const auto start = std::chrono::steady_clock::now();
    const RunResult run = SimulateToCsv(scenario, out, interruption.token(), &problem, &rows);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!problem.ok()) throw std::runtime_error(problem.message());
    if (run.status == RunStatus::kStopped) {
      std::cerr << fmt::format("tandemtune: interrupted at t = {} s of {} s; nothing written\n",
                               run.end_time, scenario.simulation.horizon);
      return interruption.exit_code();
    }
    std::cout << RunReport(scenario, run, wall);
    if (IsMonteCarlo(scenario)) {
      // docs/robust.md: the series is the nominal model's; the samples are summarised.
      Workspace workspace;
      const PointResult p = EvaluateSamples(scenario, run, workspace, interruption.token());
      if (p.status == RunStatus::kStopped) return interruption.exit_code();
      const MetricKind metric = scenario.tuning.metric;
      const auto cell = [](double v) { return std::isfinite(v) ? fmt::format("{:.9f}", v) : "-"; };
      std::cout << fmt::format(
          "monte carlo     {} samples, {} ok; {} [{}]: median {}, 95th percentile {}, worst {}; "
          "objective {} {}\n",
          p.samples, p.samples_ok, MetricLabel(metric), MetricUnit(metric), cell(p.sample_median),
          cell(p.sample_p95), cell(p.sample_worst), ToString(scenario.tuning.objective),
          cell(p.objective));
      if (p.first_failure != nullptr) {
        std::cout << fmt::format("first failed    sample {}: {}\n", p.first_failed_sample,
                                 p.first_failure);
      }
    }
    if (!out.empty()) std::cout << fmt::format("wrote {} ({} samples)\n", EchoPath(out), rows);
    return run.status == RunStatus::kOk ? kExitOk : kExitRunFailed;
  };
}

}  // namespace tandemtune::cli
