// `tandemtune bench`: sweep throughput on the default table grid, right-hand-side cost,
// time to accuracy of every integrator, and the fast path's worst error against CVODE at rtol 1e-10
// on the whole grid. Medians of several repeats; 1-thread and N-thread runs alternate, so their
// ratio is measured under the same machine load.
#include <fmt/format.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "commands.hpp"
#include "long_run.hpp"
#include "tandemtune/dynamics.hpp"
#include "tandemtune/sweep.hpp"
#include "tandemtune/version.hpp"

namespace tandemtune::cli {
namespace {

using Clock = std::chrono::steady_clock;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

SweepGrid Grid(const std::string& masses, const std::string& gains) {
  SweepGrid grid;
  grid.AddAxis({FindParameter("payload.mass"), ParseAxisFlag("--masses", "payload.mass", masses)});
  grid.AddAxis({FindParameter("follower.p_z"), ParseAxisFlag("--pz", "follower.p_z", gains)});
  return grid;
}

// Wall time of one sweep [s].
double TimeSweep(const Scenario& base, const SweepGrid& grid, int threads,
                 std::vector<PointResult>* out) {
  std::vector<PointResult> results(grid.size());
  SweepOptions options;
  options.threads = threads;
  const auto start = Clock::now();
  RunSweep(base, grid, results, options);
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  if (out != nullptr) *out = std::move(results);
  return wall;
}

double MaxPeakError(const std::vector<PointResult>& a, const std::vector<PointResult>& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double e = std::abs(a[i].metrics.peak_abs - b[i].metrics.peak_abs);
    worst = std::isfinite(e) ? std::max(worst, e) : HUGE_VAL;
  }
  return worst;
}

long PeakRssKb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

}  // namespace

Action RegisterBenchCommand(CLI::App& app) {
  struct Options {
    std::optional<std::string> threads, json;
    std::string masses = kDefaultMasses, gains = kDefaultGains;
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
    const Scenario base;  // the fast path is the default
    const SweepGrid grid = Grid(o->masses, o->gains);
    const double runs = static_cast<double>(grid.size());
    nlohmann::json j;
    j["tool"] = "tandemtune";
    j["version"] = kVersion;
    j["integrator"] = ToString(base.simulation.integrator);
    j["dense_step_s"] = base.simulation.dense_step;
    j["grid_runs"] = grid.size();
    j["threads"] = threads;
    j["repeats"] = o->repeats;

    // 1. Throughput: 1 thread and N threads alternately, medians.
    std::cout << fmt::format("sweep: {} runs of {} s, {} repeats\n", grid.size(),
                             base.simulation.horizon, o->repeats);
    TimeSweep(base, grid, threads, nullptr);  // warm-up (pages, frequency)
    std::vector<double> one, many;
    std::vector<PointResult> fast;
    for (int r = 0; r < o->repeats; ++r) {
      one.push_back(TimeSweep(base, grid, 1, nullptr));
      many.push_back(TimeSweep(base, grid, threads, &fast));
    }
    const double wall = Median(many), wall_1 = Median(one);
    j["wall_s"] = wall;
    j["wall_1_thread_s"] = wall_1;
    j["runs_per_s"] = runs / wall;
    j["runs_per_s_1_thread"] = runs / wall_1;
    j["speedup_vs_1_thread"] = wall_1 / wall;
    j["simulated_s_per_wall_s"] = runs * base.simulation.horizon / wall;
    std::cout << fmt::format(
        "  {} threads: {:.4f} s, {:.0f} runs/s, {:.0f} simulated s per wall s\n"
        "  1 thread:  {:.4f} s, {:.0f} runs/s; speedup {:.2f}x\n",
        threads, wall, runs / wall, runs * base.simulation.horizon / wall, wall_1, runs / wall_1,
        wall_1 / wall);

    // 2. The right-hand side alone, on a state in the middle of the climb.
    {
      const Model model = BuildModel(base);
      std::vector<double> x = StateAtSample(model, base.simulation, 500);  // mid-climb
      std::vector<double> dx(x.size());
      std::vector<double> ns;
      constexpr int kEvals = 200000;
      for (int r = 0; r < o->repeats; ++r) {
        const auto start = Clock::now();
        for (int i = 0; i < kEvals; ++i) {
          EvaluateDerivatives(model, x.data(), dx.data());
          x[0] += dx[0] * 1e-300;  // keeps the loop from being optimised away
        }
        ns.push_back(1e9 * std::chrono::duration<double>(Clock::now() - start).count() / kEvals);
      }
      j["rhs_ns_per_eval"] = Median(ns);
      std::cout << fmt::format("right-hand side: {:.1f} ns per evaluation\n", Median(ns));
    }

    // 3. The fast path against CVODE at rtol 1e-10 on the whole grid.
    Scenario reference = base;
    reference.simulation.integrator = IntegratorKind::kCvode;
    reference.simulation.cvode_rtol = 1e-10;
    reference.simulation.cvode_atol = 1e-12;
    std::vector<PointResult> exact;
    const double reference_wall = TimeSweep(reference, grid, threads, &exact);
    j["max_err_vs_cvode_m"] = MaxPeakError(fast, exact);
    j["cvode_reference_wall_s"] = reference_wall;
    std::cout << fmt::format(
        "accuracy: fast path vs CVODE (rtol 1e-10) on all {} runs: max |peak error| {:.3e} m "
        "(CVODE took {:.1f} s)\n",
        grid.size(), MaxPeakError(fast, exact), reference_wall);

    // 4. Time to accuracy of each integrator, on six gains across the grid (21 x 6 runs).
    const SweepGrid subset = Grid(o->masses, "40:34:210");
    std::vector<PointResult> subset_exact;
    TimeSweep(reference, subset, threads, &subset_exact);
    struct Config {
      const char* name;
      IntegratorKind kind;
      double value;
    };
    const Config configs[] = {{"rk4", IntegratorKind::kRk4, 0.001},
                              {"rk4", IntegratorKind::kRk4, 0.002},
                              {"rk4", IntegratorKind::kRk4, 0.004},
                              {"rk4_dense", IntegratorKind::kRk4Dense, 0.01},
                              {"rk4_dense", IntegratorKind::kRk4Dense, 0.02},
                              {"rk4_dense", IntegratorKind::kRk4Dense, 0.03},
                              {"rk4_dense", IntegratorKind::kRk4Dense, 0.0375},
                              {"cvode", IntegratorKind::kCvode, 1e-6},
                              {"cvode", IntegratorKind::kCvode, 1e-8},
                              {"cvode", IntegratorKind::kCvode, 1e-10}};
    std::cout << fmt::format(
        "time to accuracy, {} runs, 1 thread (ms per run, max |peak error| [m]):\n", subset.size());
    nlohmann::json tta = nlohmann::json::array();
    for (const Config& c : configs) {
      Scenario s = base;
      s.simulation.integrator = c.kind;
      if (c.kind == IntegratorKind::kRk4) s.simulation.rk4_step = c.value;
      if (c.kind == IntegratorKind::kRk4Dense) s.simulation.dense_step = c.value;
      if (c.kind == IntegratorKind::kCvode) {
        s.simulation.cvode_rtol = c.value;
        s.simulation.cvode_atol = c.value * 1e-2;
      }
      if (const std::string problem = Validate(s); !problem.empty()) {
        throw std::runtime_error(fmt::format("bench configuration: {}", problem));
      }
      std::vector<double> walls;
      std::vector<PointResult> results;
      for (int r = 0; r < std::min(o->repeats, 3); ++r)
        walls.push_back(TimeSweep(s, subset, 1, &results));
      const double ms = 1e3 * Median(walls) / static_cast<double>(subset.size());
      const double err = MaxPeakError(results, subset_exact);
      const std::string setting = c.kind == IntegratorKind::kCvode
                                      ? fmt::format("rtol {}", c.value)
                                      : fmt::format("step {} s", c.value);
      std::cout << fmt::format("  {:<10} {:<12} {:8.3f} ms  {:.2e}\n", c.name, setting, ms, err);
      tta.push_back(
          {{"integrator", c.name}, {"setting", c.value}, {"ms_per_run", ms}, {"max_err_m", err}});
    }
    j["time_to_accuracy"] = tta;

    // 5. How the cost grows with grid size and horizon (optional).
    if (o->scaling) {
      nlohmann::json grow = nlohmann::json::array();
      std::cout << "scaling (" << threads << " threads):\n";
      const std::pair<const char*, const char*> grids[] = {{"0:1:5", "40:5:210"},
                                                           {"0:0.25:5", "40:5:210"},
                                                           {"0:0.125:5", "40:2.5:210"},
                                                           {"0:0.05:5", "40:1:210"}};
      for (const auto& [m, g] : grids) {
        const SweepGrid sized = Grid(m, g);
        for (double horizon : {7.5, 15.0, 30.0}) {
          Scenario s = base;
          s.simulation.horizon = horizon;
          std::vector<double> walls;
          for (int r = 0; r < std::min(o->repeats, 3); ++r)
            walls.push_back(TimeSweep(s, sized, threads, nullptr));
          const double w = Median(walls);
          std::cout << fmt::format(
              "  {:6} runs x {:4} s: {:8.4f} s, {:.3f} ms per run, peak RSS {} MiB\n", sized.size(),
              horizon, w, 1e3 * w / sized.size(), PeakRssKb() / 1024);
          grow.push_back({{"runs", sized.size()},
                          {"horizon_s", horizon},
                          {"wall_s", w},
                          {"peak_rss_kib", PeakRssKb()}});
        }
      }
      j["scaling"] = grow;
    }
    j["peak_rss_kib"] = PeakRssKb();
    if (o->json) WriteOutput(*o->json, j.dump(2) + "\n");
    return kExitOk;
  };
}

}  // namespace tandemtune::cli
