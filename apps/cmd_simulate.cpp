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
#include "tandemtune/dynamics.hpp"
#include "tandemtune/model.hpp"
#include "tandemtune/simulator.hpp"
#include "tandemtune/text.hpp"
#include "tandemtune/timeseries.hpp"

namespace tandemtune::cli {
namespace {

std::string Meters(double v) {
  return std::isfinite(v) ? fmt::format("{:.9f}", v) : "nan";
}

}  // namespace

Action RegisterSimulateCommand(CLI::App& app) {
  struct Options {
    std::optional<std::string> scenario, mass, pz, integrator, out;
    std::vector<std::string> sets;
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd =
      app.add_subcommand("simulate", "Simulate one closed-loop run and print its metrics");
  cmd->add_option("--scenario", options->scenario,
                  "Scenario YAML file (default: the embedded paper scenario)");
  cmd->add_option("--mass", options->mass, "Payload mass mP [kg] (default 5)");
  cmd->add_option("--pz", options->pz, "Follower vertical gain P_Z [rpm/N] (default 200)");
  cmd->add_option("--integrator", options->integrator,
                  "rk4_dense (default: fast, dense output), rk4 (fixed 4 ms) or cvode (reference)");
  cmd->add_option("--set", options->sets, "Override one parameter: key=value (repeatable)");
  cmd->add_option("--out", options->out, "Write the time series to this CSV file");
  return [options, cmd]() {
    if (!cmd->parsed()) return -1;
    std::vector<Override> overrides;
    for (const std::string& s : options->sets) overrides.push_back(ParseSetOption(s));
    if (options->mass) overrides.push_back({"--mass", "payload.mass", *options->mass});
    if (options->pz) overrides.push_back({"--pz", "follower.p_z", *options->pz});
    if (options->integrator) {
      overrides.push_back({"--integrator", "simulation.integrator", *options->integrator});
    }
    const Scenario scenario = LoadScenario(options->scenario, overrides);
    if (options->out) {
      IoPlan plan;
      if (options->scenario) plan.AddInput("--scenario", *options->scenario);
      plan.AddOutput("--out", *options->out);
      CheckPlan(plan);
    }

    const Model model = BuildModel(scenario);
    const SimulationParams& numerics = scenario.simulation;
    // The series goes to a temporary beside --out as the run goes; it replaces --out only when
    // the run has reached its horizon (or diverged: then it says so), never when interrupted.
    AtomicFileWriter out;
    std::optional<CsvTimeSeries> csv;
    if (options->out && World().root()) {
      if (std::string problem = out.Open(*options->out); !problem.empty()) {
        throw std::runtime_error(problem);
      }
      csv.emplace(model, out);
    }
    Interruption interruption;
    Workspace workspace;
    const auto start = std::chrono::steady_clock::now();
    const RunResult run =
        Simulate(model, numerics, workspace, csv ? &*csv : nullptr, interruption.token());
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (run.status == RunStatus::kStopped) {
      std::cerr << fmt::format("tandemtune: interrupted at t = {} s of {} s; nothing written\n",
                               run.end_time, numerics.horizon);
      return interruption.exit_code();
    }

    const Metrics& m = run.metrics;
    std::string integrator = ToString(numerics.integrator);
    const std::string halved =
        run.halvings > 0 ? fmt::format(", unstable there: the step halved {} times, to {} s",
                                       run.halvings, run.step)
                         : "";
    switch (numerics.integrator) {
      case IntegratorKind::kRk4Dense:
        integrator += fmt::format(" (step {} s{})", numerics.dense_step, halved);
        break;
      case IntegratorKind::kRk4:
        integrator += fmt::format(" (step {} s{})", numerics.rk4_step, halved);
        break;
      case IntegratorKind::kCvode:
        integrator += fmt::format(" ({}, rtol {}, atol {})",
                                  numerics.cvode_method == CvodeMethod::kBdf ? "BDF" : "Adams",
                                  numerics.cvode_rtol, numerics.cvode_atol);
        break;
    }
    std::cout << fmt::format(
        "mP = {} kg, P_Z = {} rpm/N, {} s horizon sampled every {} s, integrator {}\n"
        "status          {}{}\n"
        "peak |Err_z|    {} m\n"
        "max Err_z       {} m\n"
        "min Err_z       {} m\n"
        "rms Err_z       {} m\n"
        "iae Err_z       {} m*s\n"
        "final Err_z     {} m\n"
        "integrator      {} steps, {} right-hand-side evaluations, {:.4f} s wall\n",
        scenario.payload.mass, scenario.follower.p_z, numerics.horizon, numerics.output_step,
        integrator, ToString(run.status),
        run.status == RunStatus::kOk ? ""
                                     : fmt::format(" at t = {} s: {}", run.end_time, run.reason),
        Meters(m.peak_abs), Meters(m.max), Meters(m.min), Meters(m.rms), Meters(m.iae),
        Meters(m.final_value), run.stats.steps, run.stats.rhs_evals, wall);
    if (csv) {
      std::string problem = csv->Flush();
      if (problem.empty()) problem = out.Commit();
      if (!problem.empty()) throw std::runtime_error(problem);
      std::cout << fmt::format("wrote {} ({} samples)\n", Echo(*options->out), csv->rows());
    }
    return run.status == RunStatus::kOk ? kExitOk : kExitRunFailed;
  };
}

}  // namespace tandemtune::cli
