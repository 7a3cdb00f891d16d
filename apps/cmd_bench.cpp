// `tandemtune bench`: sweep throughput on the default table grid, right-hand-side cost, time to
// accuracy of every integrator, and the fast path's worst error against CVODE at rtol 1e-10 on the
// whole grid (benchmark.hpp). Medians of several repeats; 1-thread and N-thread runs alternate, so
// their ratio is measured under the same machine load.
#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "commands.hpp"
#include "long_run.hpp"
#include "tandemtune/studies/benchmark.hpp"

namespace tandemtune::cli {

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
    const BenchResult result =
        RunBench(plan, [](const std::string& line) { std::cout << line << "\n"
                                                               << std::flush; });
    OrThrow(result.status);
    if (o->request.json) WriteOutput(*o->request.json, result.json);
    return kExitOk;
  };
}

}  // namespace tandemtune::cli
