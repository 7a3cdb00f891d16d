// `tandemtune simulate`: one closed-loop run; the time series as CSV, the metrics and an integrator
// summary on the console (timeseries.hpp's RunSimulation).
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "commands.hpp"
#include "long_run.hpp"
#include "tandemtune/engine/timeseries.hpp"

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
    std::vector<Override> flags;  // after the --sets
    if (options->mass) flags.push_back({"mass", "payload.mass", *options->mass});
    if (options->pz) flags.push_back({"pz", "follower.p_z", *options->pz});
    if (options->integrator) {
      flags.push_back({"integrator", "simulation.integrator", *options->integrator});
    }
    const Scenario scenario =
        LoadScenario(options->scenario, options->sets, options->monte_carlo, flags);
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

}  // namespace tandemtune::cli
