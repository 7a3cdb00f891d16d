// `tandemtune bench`: sweep throughput on the default table grid, right-hand-side cost,
// time to accuracy of every integrator, and the fast path's worst error against CVODE at rtol 1e-10
// on the whole grid. Medians of several repeats; 1-thread and N-thread runs alternate, so their
// ratio is measured under the same machine load.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "commands.hpp"
#include "long_run.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/studies/benchmark.hpp"

namespace tandemtune::cli {

Action RegisterBenchCommand(CLI::App& app) {
  struct Options {
    std::optional<std::string> threads, json;
    std::string masses = kDefaultMasses, gains = kDefaultGains, coupling = "paper";
    int repeats = 5;
    bool scaling = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd =
      app.add_subcommand("bench", "Measure sweep throughput, integrator cost and accuracy");
  cmd->add_option("--threads", o->threads,
                  "OpenMP threads for the parallel runs (default: all cores)");
  cmd->add_option("--json", o->json, "Also write the figures as JSON to this file");
  cmd->add_option("--repeats", o->repeats, "Repeats per timing (the median is reported)")
      ->capture_default_str();
  cmd->add_flag("--scaling", o->scaling, "Also measure the cost against grid size and horizon");
  cmd->add_option("--masses", o->masses, "Grid masses [kg] (default: the table grid)")
      ->capture_default_str();
  cmd->add_option("--pz", o->gains, "Grid gains [rpm/N] (default: the table grid)")
      ->capture_default_str();
  cmd->add_option("--coupling", o->coupling,
                  "paper (the sweep grid) or physical (one run per law and grip at each of "
                  "--masses, default 5 kg, P_Z from --pz, default 140)")
      ->capture_default_str();
  return [o, cmd]() {
    if (!cmd->parsed()) return -1;
    const int threads = ParseThreads(o->threads);
    if (o->repeats < 1 || o->repeats > 1000) {
      throw InputError(fmt::format("--repeats: must be from 1 to 1000 (got {})", o->repeats));
    }
    if (o->json) {
      IoPlan plan;
      plan.AddOutput("--json", *o->json);
      CheckPlan(plan);
    }
    if (o->coupling == "physical") {
      PhysicalBenchOptions bench;
      if (o->masses != kDefaultMasses) {
        bench.masses = ParseAxisFlag("--masses", "payload.mass", o->masses);
      }
      if (o->gains != kDefaultGains) {
        const std::vector<double> gains = ParseAxisFlag("--pz", "follower.p_z", o->gains);
        if (gains.size() != 1) {
          throw InputError(
              fmt::format("--pz: takes one gain with --coupling physical (got {})", gains.size()));
        }
        bench.gain = gains[0];
      }
      bench.threads = threads;
      bench.repeats = o->repeats;
      PhysicalBenchReport report;
      const auto print = [](const std::string& line) { std::cout << line << "\n" << std::flush; };
      if (std::string p = RunPhysicalBenchmark(bench, print, &report); !p.empty()) {
        throw InputError(p);
      }
      if (o->json) WriteOutput(*o->json, PhysicalBenchJson(bench, report));
      return kExitOk;
    }
    if (o->coupling != "paper") {
      throw InputError(
          fmt::format("--coupling: must be paper or physical (got '{}')", Echo(o->coupling)));
    }
    BenchOptions bench;
    bench.masses = ParseAxisFlag("--masses", "payload.mass", o->masses);
    bench.gains = ParseAxisFlag("--pz", "follower.p_z", o->gains);
    if (o->gains != kDefaultGains) bench.physical_gains = bench.gains;
    bench.threads = threads;
    bench.repeats = o->repeats;
    bench.scaling = o->scaling;
    BenchReport report;
    const auto print = [](const std::string& line) { std::cout << line << "\n" << std::flush; };
    if (std::string p = RunBenchmark(bench, print, &report); !p.empty()) throw InputError(p);
    if (o->json) WriteOutput(*o->json, BenchJson(bench, report));
    return kExitOk;
  };
}

}  // namespace tandemtune::cli
