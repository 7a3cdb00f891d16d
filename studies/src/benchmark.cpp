#include "tandemtune/studies/benchmark.hpp"

#include <fmt/format.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "bench_util.hpp"
#include "tandemtune/core/batch.hpp"
#include "tandemtune/core/internal/dynamics.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/core/version.hpp"
#include "tandemtune/optimize/grid.hpp"
#include "tandemtune/optimize/sweep.hpp"
#include "tandemtune/optimize/table.hpp"

namespace tandemtune {

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(BenchReport::Accuracy, integrator, setting, ms_per_run,
                                   max_err_m, batched, grid_max_err_m, robust_max_err_m,
                                   rhs_per_run)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(BenchReport::Scaling, runs, horizon_s, wall_s, peak_rss_kib,
                                   path, samples)

namespace {

using Clock = std::chrono::steady_clock;

SweepGrid Grid(std::vector<double> masses, std::vector<double> gains) {
  SweepGrid grid;
  (void)grid.AddAxis({FindParameter("payload.mass"), std::move(masses)});
  (void)grid.AddAxis({FindParameter("follower.p_z"), std::move(gains)});
  return grid;
}

std::vector<double> Range(const char* key, const char* text) {
  std::vector<double> values;
  std::string warning;
  if (Status p = ParseAxisValues(*FindParameter(key), text, &values, &warning); !p.ok()) {
    throw std::logic_error(p.message());
  }
  return values;
}

double MaxPeakError(const std::vector<PointResult>& a, const std::vector<PointResult>& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double e = std::abs(a[i].metrics.peak_abs - b[i].metrics.peak_abs);
    worst = std::isfinite(e) ? std::max(worst, e) : HUGE_VAL;
  }
  return worst;
}

Scenario With(Scenario s, std::initializer_list<std::pair<const char*, const char*>> sets) {
  for (const auto& [key, value] : sets) {
    if (Status p = ApplyOverride(key, value, &s); !p.ok()) throw std::logic_error(p.message());
  }
  return s;
}

// `s` run by `kind` at rtol (atol two decades below), BDF where it is CVODE's `method`.
Scenario Integrated(Scenario s, IntegratorKind kind, double rtol,
                    CvodeMethod method = CvodeMethod::kAdams) {
  s.simulation.integrator = kind;
  s.simulation.cvode_method = method;
  s.simulation.rtol = rtol;
  s.simulation.atol = rtol * 1e-2;
  return s;
}

// `s` with the robust table's model error (kF ±5 %, inertia ±10 %, τ_m ±10 %, mass estimate
// ±10 %, the quantile objective) and `samples` samples.
Scenario RobustSpread(const Scenario& s, const char* samples) {
  return With(s, {{"monte_carlo.samples", samples},
                  {"uncertainty.thrust_constant", "0.05"},
                  {"uncertainty.inertia", "0.1"},
                  {"uncertainty.rotor_time_constant", "0.1"},
                  {"disturbance.mass_estimate", "0.1"},
                  {"tuning.objective", "quantile"}});
}

// The whole table as `table` makes it: the grid, then the refinement of every mass.
double TimeTable(const Scenario& base, const SweepGrid& grid, int threads, bool batch,
                 std::vector<TableRow>* rows) {
  const auto start = Clock::now();
  std::vector<PointResult> sweep;
  TimeSweep(base, grid, threads, &sweep, batch);
  std::vector<TableRow> out(grid.axes()[0].values.size());
  TableOptions options;
  options.threads = threads;
  options.refine.batch = batch;
  RefineTable(base, grid, sweep, out, options);
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  *rows = std::move(out);
  return wall;
}

// Every row's gain, error and evaluation count the same bits.
bool TablesIdentical(const std::vector<TableRow>& a, const std::vector<TableRow>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].evals != b[i].evals ||
        std::memcmp(&a[i].gain_opt, &b[i].gain_opt, sizeof(double)) != 0 ||
        std::memcmp(&a[i].err_opt, &b[i].err_opt, sizeof(double)) != 0)
      return false;
  }
  return true;
}

// A whole table batched (the median of `repeats`) and one run at a time (once).
BenchReport::Table TimeBothTables(const Scenario& s, const SweepGrid& grid, int threads,
                                  int repeats) {
  BenchReport::Table t;
  t.runs = grid.size() * static_cast<std::size_t>(s.monte_carlo.samples + 1);
  std::vector<TableRow> batched, scalar;
  std::vector<double> walls;
  for (int k = 0; k < repeats; ++k) walls.push_back(TimeTable(s, grid, threads, true, &batched));
  t.batched_s = Median(walls);
  t.scalar_s = TimeTable(s, grid, threads, false, &scalar);
  t.identical = TablesIdentical(batched, scalar);
  return t;
}

long PeakRssKb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

}  // namespace

Scenario RealisticPaperScenario(int samples) {
  const std::string n = std::to_string(samples);
  return With(Scenario{}, {{"monte_carlo.samples", n.c_str()},
                           {"disturbance.force_sensor.noise", "0.3"},
                           {"uncertainty.thrust_constant", "0.05"},
                           {"tuning.objective", "quantile"},
                           {"tuning.objective_level", "0.95"}});
}

// data/scenarios/realistic.yaml, key by key (tests/pipeline_test.cpp reads the file and checks that
// they agree), on the physical coupling.
Scenario RealisticPhysicalScenario(int samples) {
  const std::string n = std::to_string(samples);
  return With(Scenario{}, {{"vehicle.rotor_min", "3000"},
                           {"vehicle.rotor_max", "10000"},
                           {"uncertainty.thrust_constant", "0.05"},
                           {"disturbance.mass_estimate", "0.10"},
                           {"disturbance.force_sensor.noise", "0.1"},
                           {"disturbance.force_sensor.bandwidth", "50"},
                           {"disturbance.force_sensor.bias", "0.2"},
                           {"disturbance.imu.accel_noise", "0.02"},
                           {"disturbance.imu.accel_bias", "0.05"},
                           {"disturbance.leader_position_noise", "0.02"},
                           {"disturbance.wind.mean.x", "1.5"},
                           {"disturbance.wind.turbulence", "0.5"},
                           {"disturbance.wind.drag", "0.25"},
                           {"disturbance.wind.beam_drag", "0.3"},
                           {"monte_carlo.samples", n.c_str()},
                           {"monte_carlo.seed", "1"},
                           {"tuning.objective", "quantile"},
                           {"tuning.objective_level", "0.95"},
                           {"simulation.coupling", "physical"},
                           {"follower.law", "far_end"},
                           {"grip.kind", "pin"}});
}

Status RunBenchmark(const BenchOptions& o, const std::function<void(const std::string&)>& on_line,
                    BenchReport* report) {
  if (Status p = CheckRepeats(o.repeats); !p.ok()) return p;
  if (o.threads < 1)
    return Status::Invalid(fmt::format("threads: must be >= 1 (got {})", o.threads));
  if (o.realistic_samples < 1) {
    return Status::InvalidField("realistic_samples",
                                fmt::format("must be at least 1 (got {})", o.realistic_samples));
  }
  const auto say = [&](const std::string& line) {
    if (on_line) on_line(line);
  };
  BenchReport& r = *report;
  const Scenario base;  // the fast path is the default
  const SweepGrid grid = Grid(o.masses, o.gains);
  if (Status p = grid.ValidatePoints(base); !p.ok()) return Status::Invalid(p.message());
  const double runs = static_cast<double>(grid.size());
  r.grid_runs = grid.size();
  r.horizon_s = base.simulation.horizon;
  r.dense_step_s = base.simulation.dense_step;

  // 1. Throughput: 1 thread and N threads alternately, medians.
  say(fmt::format("sweep: {} runs of {} s, {} repeats", grid.size(), base.simulation.horizon,
                  o.repeats));
  TimeSweep(base, grid, o.threads, nullptr);  // warm-up (pages, frequency)
  std::vector<double> one, many;
  std::vector<PointResult> fast;
  for (int k = 0; k < o.repeats; ++k) {
    one.push_back(TimeSweep(base, grid, 1, nullptr));
    many.push_back(TimeSweep(base, grid, o.threads, &fast));
  }
  r.wall_s = Median(many);
  r.wall_1_thread_s = Median(one);
  r.batch_width = BatchWidth();
  r.batch_isa = BatchInstructionSet();
  say(fmt::format(
      "  batches of {} runs ({}), {} threads: {:.4f} s, {:.0f} runs/s, {:.0f} simulated "
      "s per wall s\n"
      "  1 thread:  {:.4f} s, {:.0f} runs/s; speedup {:.2f}x",
      r.batch_width, r.batch_isa, o.threads, r.wall_s, runs / r.wall_s,
      runs * base.simulation.horizon / r.wall_s, r.wall_1_thread_s, runs / r.wall_1_thread_s,
      r.wall_1_thread_s / r.wall_s));
  {  // the scalar baseline: one run at a time, alternating with the batches' own repeats
    std::vector<double> scalar_one, scalar_many, batch_one, batch_many;
    std::vector<PointResult> scalar;
    for (int k = 0; k < o.repeats; ++k) {
      scalar_one.push_back(TimeSweep(base, grid, 1, nullptr, false));
      scalar_many.push_back(TimeSweep(base, grid, o.threads, &scalar, false));
    }
    r.scalar_wall_s = Median(scalar_many);
    r.scalar_wall_1_thread_s = Median(scalar_one);
    r.max_err_batch_vs_scalar_m = MaxPeakError(fast, scalar);
    const double evals = static_cast<double>(fast[0].stats.rhs_evals);
    r.rhs_per_run = evals;
    say(fmt::format(
        "  one run at a time, {} threads: {:.4f} s, {:.0f} runs/s; 1 thread: {:.4f} s, {:.0f} "
        "runs/s\n"
        "  batches against one at a time: {:.2f}x ({} threads), {:.2f}x (1 thread); "
        "max |peak difference| {:.1e} m\n"
        "  sweep time per right-hand side (1 thread, everything included): {:.1f} ns batched, "
        "{:.1f} ns one at a time",
        o.threads, r.scalar_wall_s, runs / r.scalar_wall_s, r.scalar_wall_1_thread_s,
        runs / r.scalar_wall_1_thread_s, r.scalar_wall_s / r.wall_s, o.threads,
        r.scalar_wall_1_thread_s / r.wall_1_thread_s, r.max_err_batch_vs_scalar_m,
        1e9 * r.wall_1_thread_s / (runs * evals), 1e9 * r.scalar_wall_1_thread_s / (runs * evals)));
  }

  // 2. The right-hand side alone, on a state in the middle of the climb.
  {
    const Model model = BuildModel(base);
    std::vector<double> x = StateAtSample(model, base.simulation, 500);  // mid-climb
    std::vector<double> dx(x.size());
    std::vector<double> ns;
    constexpr int kEvals = 200000;
    for (int k = 0; k < o.repeats; ++k) {
      const auto start = Clock::now();
      for (int i = 0; i < kEvals; ++i) {
        EvaluateDerivatives(model, x.data(), dx.data());
        x[0] += dx[0] * 1e-300;  // keeps the loop from being optimised away
      }
      ns.push_back(1e9 * std::chrono::duration<double>(Clock::now() - start).count() / kEvals);
    }
    r.rhs_ns = Median(ns);
    say(fmt::format("right-hand side: {:.1f} ns per evaluation", r.rhs_ns));
  }

  // 3. The fast path against CVODE at rtol 1e-10 on the whole grid.
  const Scenario reference = Integrated(base, IntegratorKind::kCvode, 1e-10);
  std::vector<PointResult> exact;
  r.cvode_wall_s = TimeSweep(reference, grid, o.threads, &exact);
  r.max_err_vs_cvode_m = MaxPeakError(fast, exact);
  say(fmt::format(
      "accuracy: fast path vs CVODE (rtol 1e-10) on all {} runs: max |peak error| {:.3e} m "
      "(CVODE took {:.1f} s)",
      grid.size(), r.max_err_vs_cvode_m, r.cvode_wall_s));

  // 4. Time to accuracy of each integrator, on six gains across the grid.
  const SweepGrid subset = Grid(o.masses, Range("follower.p_z", "40:34:210"));
  std::vector<PointResult> subset_exact, robust_exact;
  TimeSweep(reference, subset, o.threads, &subset_exact);
  // The robust subset: the model-error samples of the robust table, 10 at each subset point.
  const auto robust_of = [](Scenario s) { return RobustSpread(s, "10"); };
  TimeSweep(robust_of(reference), subset, o.threads, &robust_exact);
  const auto max_objective_error = [](const std::vector<PointResult>& a,
                                      const std::vector<PointResult>& b) {
    double worst = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const double e = std::abs(a[i].objective - b[i].objective);
      worst = std::isfinite(e) ? std::max(worst, e) : HUGE_VAL;
    }
    return worst;
  };
  struct Config {
    const char* name;
    IntegratorKind kind;
    double value;
    bool batched = false;
  };
  const Config configs[] = {{"rk4", IntegratorKind::kRk4, 0.001},
                            {"rk4", IntegratorKind::kRk4, 0.004},
                            {"rk4_dense", IntegratorKind::kRk4Dense, 0.01},
                            {"rk4_dense", IntegratorKind::kRk4Dense, 0.02},
                            {"rk4_dense", IntegratorKind::kRk4Dense, 0.03},
                            {"rk4_dense", IntegratorKind::kRk4Dense, 0.0375},
                            {"rk4_dense", IntegratorKind::kRk4Dense, 0.03, true},
                            {"rk4_dense", IntegratorKind::kRk4Dense, 0.0375, true},
                            {"dp5", IntegratorKind::kDp5, 0.03},
                            {"dp5", IntegratorKind::kDp5, 0.05},
                            {"dp5", IntegratorKind::kDp5, 0.06},
                            {"dopri5", IntegratorKind::kDopri5, 1e-4},
                            {"dopri5", IntegratorKind::kDopri5, 1e-5},
                            {"dopri5", IntegratorKind::kDopri5, 1e-6},
                            {"cvode", IntegratorKind::kCvode, 1e-6},
                            {"cvode", IntegratorKind::kCvode, 1e-8},
                            {"cvode", IntegratorKind::kCvode, 1e-10}};
  r.accuracy_runs = subset.size();
  say(fmt::format(
      "time to accuracy, {} runs, 1 thread, one run at a time unless batched (ms per run, "
      "right-hand sides per run, max |peak error| [m] on them, on the whole grid's {} runs, on "
      "the robust subset's objectives):",
      subset.size(), grid.size()));
  for (const Config& c : configs) {
    Scenario s = base;
    s.simulation.integrator = c.kind;
    if (c.kind == IntegratorKind::kRk4) s.simulation.rk4_step = c.value;
    if (c.kind == IntegratorKind::kRk4Dense || c.kind == IntegratorKind::kDp5) {
      s.simulation.dense_step = c.value;
    }
    if (c.kind == IntegratorKind::kCvode || c.kind == IntegratorKind::kDopri5) {
      s.simulation.rtol = c.value;
      s.simulation.atol = c.value * 1e-2;
    }
    if (Status problem = Validate(s); !problem.ok()) {
      throw std::logic_error(fmt::format("bench configuration: {}", problem.message()));
    }
    std::vector<double> walls;
    std::vector<PointResult> results;
    for (int k = 0; k < std::min(o.repeats, 3); ++k) {
      walls.push_back(TimeSweep(s, subset, 1, &results, c.batched));
    }
    BenchReport::Accuracy a{c.name, c.value,
                            1e3 * Median(walls) / static_cast<double>(subset.size()),
                            MaxPeakError(results, subset_exact), c.batched};
    a.rhs_per_run = results[0].stats.rhs_evals;
    a.grid_max_err_m = a.robust_max_err_m = std::numeric_limits<double>::quiet_NaN();
    // The fast candidates, on the whole grid and the robust subset.
    if (c.kind == IntegratorKind::kDopri5 ||
        (c.kind != IntegratorKind::kCvode && c.value >= 0.004)) {
      std::vector<PointResult> whole, robust;
      TimeSweep(s, grid, o.threads, &whole, c.batched);
      a.grid_max_err_m = MaxPeakError(whole, exact);
      TimeSweep(robust_of(s), subset, o.threads, &robust, c.batched);
      a.robust_max_err_m = max_objective_error(robust, robust_exact);
    }
    const std::string setting =
        c.kind == IntegratorKind::kCvode || c.kind == IntegratorKind::kDopri5
            ? fmt::format("rtol {}", c.value)
            : fmt::format("step {} s", c.value);
    say(fmt::format("  {:<10} {:<12} {:<8} {:8.3f} ms {:6} rhs  {:.2e}  {:.2e}  {:.2e}", c.name,
                    setting, c.batched ? "batched" : "", a.ms_per_run, a.rhs_per_run, a.max_err_m,
                    a.grid_max_err_m, a.robust_max_err_m));
    r.time_to_accuracy.push_back(a);
  }

  {  // the physical coupling's stiff path
    const Scenario physical = With(base, {{"simulation.coupling", "physical"},
                                          {"follower.law", "far_end"},
                                          {"grip.kind", "pin"},
                                          {"payload.mass", "5"}});
    const SweepGrid gains = Grid(
        {5.0}, o.physical_gains.empty() ? Range("follower.p_z", "40:1:210") : o.physical_gains);
    r.physical_runs = gains.size();
    r.physical_step_s = ResolveRun(BuildModel(physical), physical.simulation).dense_step;
    Scenario bdf = physical;
    bdf.simulation.stiff_method = StiffMethod::kBdf;
    const Scenario tight = Integrated(physical, IntegratorKind::kCvode, 1e-10, CvodeMethod::kBdf);
    std::vector<PointResult> exact, batched, by_bdf;
    r.physical_reference_wall_s = TimeSweep(tight, gains, o.threads, &exact);
    std::vector<double> walls, scalar_walls, bdf_walls;
    for (int k = 0; k < o.repeats; ++k) {
      walls.push_back(TimeSweep(physical, gains, o.threads, &batched));
      scalar_walls.push_back(TimeSweep(physical, gains, o.threads, nullptr, false));
      bdf_walls.push_back(TimeSweep(bdf, gains, o.threads, &by_bdf));
    }
    r.physical_wall_s = Median(walls);
    r.physical_scalar_wall_s = Median(scalar_walls);
    r.physical_bdf_wall_s = Median(bdf_walls);
    const Scenario dirk = Integrated(physical, IntegratorKind::kDirk, 1e-4);
    std::vector<PointResult> by_dirk;
    r.physical_dirk_wall_s = TimeSweep(dirk, gains, o.threads, &by_dirk);
    r.physical_dirk_max_err_m = MaxPeakError(by_dirk, exact);
    r.physical_max_err_m = MaxPeakError(batched, exact);
    r.physical_rhs_per_run = static_cast<double>(batched[0].stats.rhs_evals);
    r.physical_bdf_max_err_m = MaxPeakError(by_bdf, exact);
    const double n = static_cast<double>(gains.size());
    say(fmt::format(
        "physical coupling (far_end, pin, 5 kg, {} runs, {} threads): rk4_dense at {:.4f} s in "
        "batches {:.0f} runs/s, one at a time {:.0f} runs/s, BDF rtol {} {:.0f} runs/s, DIRK "
        "rtol 1e-4 {:.0f} runs/s\n"
        "  max |peak error| vs BDF rtol 1e-10: {:.2e} m (explicit), {:.2e} m (BDF), {:.2e} m "
        "(DIRK)\n"
        "  thread time per right-hand side ({:.0f} per run, everything included): {:.1f} ns "
        "batched, {:.1f} ns one at a time",
        gains.size(), o.threads, r.physical_step_s, n / r.physical_wall_s,
        n / r.physical_scalar_wall_s, physical.simulation.stiff_rtol, n / r.physical_bdf_wall_s,
        n / r.physical_dirk_wall_s, r.physical_max_err_m, r.physical_bdf_max_err_m,
        r.physical_dirk_max_err_m, r.physical_rhs_per_run,
        1e9 * r.physical_wall_s * o.threads / (n * r.physical_rhs_per_run),
        1e9 * r.physical_scalar_wall_s * o.threads / (n * r.physical_rhs_per_run)));
  }

  // The 100-sample robust table.
  r.robust = TimeBothTables(RobustSpread(base, "100"), grid, o.threads, o.repeats);
  say(fmt::format(
      "robust table (100 samples, {} sample and nominal runs on the grid, {} threads): {:.2f} s "
      "in batches (median), {:.2f} s one at a time (one run): {:.2f}x; tables {}",
      r.robust.runs, o.threads, r.robust.batched_s, r.robust.scalar_s,
      r.robust.scalar_s / r.robust.batched_s, r.robust.identical ? "identical" : "DIFFER"));

  if (o.realistic) {  // the realistic tables, each against its one-at-a-time twin
    const int repeats = std::min(o.repeats, 3);
    r.realistic =
        TimeBothTables(RealisticPaperScenario(o.realistic_samples), grid, o.threads, repeats);
    const SweepGrid physical_grid =
        Grid(o.realistic_physical_masses.empty() ? Range("payload.mass", "0.25:0.25:5")
                                                 : o.realistic_physical_masses,
             o.realistic_physical_gains.empty() ? Range("follower.p_z", "40:10:210")
                                                : o.realistic_physical_gains);
    r.realistic_physical = TimeBothTables(RealisticPhysicalScenario(o.realistic_samples),
                                          physical_grid, o.threads, repeats);
    const auto line = [&](const char* what, const BenchReport::Table& t) {
      say(
          fmt::format("  {}: {} runs, {:.2f} s in batches (median), {:.2f} s one at a time: "
                      "{:.2f}x; tables {}",
                      what, t.runs, t.batched_s, t.scalar_s, t.scalar_s / t.batched_s,
                      t.identical ? "identical" : "DIFFER"));
    };
    say(fmt::format("realistic tables ({} samples at the 95th percentile, {} threads):",
                    o.realistic_samples, o.threads));
    line("paper, 0.3 N force noise, kF ±5 %", r.realistic);
    line("physical, realistic.yaml, far_end, pins", r.realistic_physical);
  }

  if (o.scaling) {
    say(fmt::format("scaling ({} threads):", o.threads));
    // One row: the sweep of `sized` at `s`, the median of up to 3 repeats.
    const auto row = [&](const char* path, const Scenario& s, const SweepGrid& sized) {
      std::vector<double> walls;
      for (int k = 0; k < std::min(o.repeats, 3); ++k) {
        walls.push_back(TimeSweep(s, sized, o.threads, nullptr));
      }
      const int samples = s.monte_carlo.samples;
      const std::size_t runs_made =
          sized.size() * static_cast<std::size_t>(samples > 1 ? samples + 1 : 1);
      const BenchReport::Scaling out{
          runs_made, s.simulation.horizon, Median(walls), PeakRssKb(), path, samples};
      say(
          fmt::format("  {:8} {:4} samples, {:7} runs x {:4} s: {:8.4f} s, {:.4f} ms per run, "
                      "peak RSS {} MiB",
                      path, samples, runs_made, out.horizon_s, out.wall_s,
                      1e3 * out.wall_s / static_cast<double>(runs_made), out.peak_rss_kib / 1024));
      r.scaling.push_back(out);
    };
    const std::pair<const char*, const char*> grids[] = {{"0:1:5", "40:5:210"},
                                                         {"0:0.25:5", "40:5:210"},
                                                         {"0:0.125:5", "40:2.5:210"},
                                                         {"0:0.05:5", "40:1:210"}};
    // The physical stiff path: far_end, pin, 5 kg.
    const Scenario physical = With(
        base,
        {{"simulation.coupling", "physical"}, {"follower.law", "far_end"}, {"grip.kind", "pin"}});
    for (double horizon : {7.5, 15.0, 30.0}) {
      Scenario s = base, p = physical;
      s.simulation.horizon = p.simulation.horizon = horizon;
      for (const auto& [m, g] : grids) {
        row("paper", s, Grid(Range("payload.mass", m), Range("follower.p_z", g)));
      }
      for (const char* g : {"40:5:210", "40:1:210", "40:0.25:210"}) {
        row("physical", p, Grid({5.0}, Range("follower.p_z", g)));
      }
    }
    // The robust sweep (the robust table's model error) against the samples, on the grid.
    for (const char* samples : {"10", "30", "100"}) {
      row("robust", RobustSpread(base, samples), grid);
    }
  }
  r.peak_rss_kib = PeakRssKb();
  return {};
}

std::string BenchJson(const BenchOptions& o, const BenchReport& r) {
  const double runs = static_cast<double>(r.grid_runs);
  nlohmann::json j;
  j["tool"] = "tandemtune";
  j["version"] = kVersion;
  j["integrator"] = ToString(ResolveIntegrator(Scenario{}.simulation).integrator);
  j["dense_step_s"] = r.dense_step_s;
  j["grid_runs"] = r.grid_runs;
  j["threads"] = o.threads;
  j["repeats"] = o.repeats;
  j["wall_s"] = r.wall_s;
  j["wall_1_thread_s"] = r.wall_1_thread_s;
  j["runs_per_s"] = runs / r.wall_s;
  j["runs_per_s_1_thread"] = runs / r.wall_1_thread_s;
  j["speedup_vs_1_thread"] = r.wall_1_thread_s / r.wall_s;
  j["simulated_s_per_wall_s"] = runs * r.horizon_s / r.wall_s;
  j["rhs_ns_per_eval"] = r.rhs_ns;
  j["max_err_vs_cvode_m"] = r.max_err_vs_cvode_m;
  j["cvode_reference_wall_s"] = r.cvode_wall_s;
  j["time_to_accuracy"] = r.time_to_accuracy;
  if (o.scaling) j["scaling"] = r.scaling;
  j["peak_rss_kib"] = r.peak_rss_kib;
  j["batch_width"] = r.batch_width;
  j["batch_isa"] = r.batch_isa;
  j["scalar_wall_s"] = r.scalar_wall_s;
  j["scalar_runs_per_s"] = runs / r.scalar_wall_s;
  j["scalar_runs_per_s_1_thread"] = runs / r.scalar_wall_1_thread_s;
  j["batch_speedup"] = r.scalar_wall_s / r.wall_s;
  // 1 thread's time per right-hand side in the sweep, everything included.
  j["sweep_ns_per_rhs"] = 1e9 * r.wall_1_thread_s / (runs * r.rhs_per_run);
  j["sweep_scalar_ns_per_rhs"] = 1e9 * r.scalar_wall_1_thread_s / (runs * r.rhs_per_run);
  j["max_err_batch_vs_scalar_m"] = r.max_err_batch_vs_scalar_m;
  const double physical = static_cast<double>(r.physical_runs);
  j["physical_runs"] = r.physical_runs;
  j["physical_step_s"] = r.physical_step_s;
  j["physical_runs_per_s"] = physical / r.physical_wall_s;
  j["physical_scalar_runs_per_s"] = physical / r.physical_scalar_wall_s;
  j["physical_bdf_runs_per_s"] = physical / r.physical_bdf_wall_s;
  j["physical_max_err_m"] = r.physical_max_err_m;
  // Thread time per right-hand side, everything included.
  j["physical_ns_per_rhs"] =
      1e9 * r.physical_wall_s * o.threads / (physical * r.physical_rhs_per_run);
  j["physical_scalar_ns_per_rhs"] =
      1e9 * r.physical_scalar_wall_s * o.threads / (physical * r.physical_rhs_per_run);
  j["physical_bdf_max_err_m"] = r.physical_bdf_max_err_m;
  j["physical_dirk_runs_per_s"] = physical / r.physical_dirk_wall_s;
  j["physical_dirk_max_err_m"] = r.physical_dirk_max_err_m;
  const auto table = [&](const std::string& key, const BenchReport::Table& t) {
    j[key + "_runs"] = t.runs;
    j[key + "_table_s"] = t.batched_s;
    j[key + "_table_scalar_s"] = t.scalar_s;
    j[key + "_tables_identical"] = t.identical;
  };
  table("robust", r.robust);
  if (o.realistic) {
    j["realistic_samples"] = o.realistic_samples;
    table("realistic", r.realistic);
    table("realistic_physical", r.realistic_physical);
  }
  return j.dump(2) + "\n";
}

}  // namespace tandemtune
