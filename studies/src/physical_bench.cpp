// `tandemtune bench --coupling physical` (benchmark.hpp): the physical coupling's integrators
// against a tight CVODE BDF reference, run by run, and the default path's sweep throughput.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "bench_util.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/core/version.hpp"
#include "tandemtune/engine/file_io.hpp"
#include "tandemtune/optimize/sweep.hpp"
#include "tandemtune/studies/benchmark.hpp"

namespace tandemtune {

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(PhysicalBenchReport::Row, law, grip, integrator, is_default,
                                   mass, status, ms_per_run, rhs_evals, jacobians, factorizations,
                                   peak_m, err_vs_reference_m)

namespace {

using Clock = std::chrono::steady_clock;

struct Setting {
  std::string name;
  SimulationParams numerics;
  bool is_default = false;
};

// The stiff path at three tolerances with each Jacobian, the exact one on the dense LU at the
// default tolerance, and RK4 at 1 and 0.5 ms.
std::vector<Setting> Settings(const SimulationParams& base) {
  std::vector<Setting> out;
  const SimulationParams resolved = ResolveIntegrator(base);
  for (JacobianKind jacobian : {JacobianKind::kAutodiff, JacobianKind::kDifferences}) {
    for (double rtol : {1e-4, 1e-5, 1e-6}) {
      SimulationParams n = base;
      n.integrator = IntegratorKind::kCvode;
      n.cvode_method = CvodeMethod::kBdf;
      n.cvode_jacobian = jacobian;
      n.rtol = rtol;
      // The default's own atol at the default's rtol (the step counts are sensitive to its last
      // digits), else two decades below rtol.
      n.atol = rtol == resolved.rtol ? resolved.atol : rtol * 1e-2;
      n.cvode_max_order = resolved.cvode_max_order;  // base is physical: resolved is BDF
      out.push_back({fmt::format("bdf {} rtol {}", ToString(jacobian), rtol), n, false});
      if (jacobian == JacobianKind::kAutodiff && rtol == resolved.rtol) {
        n.cvode_linear_solver = LinearSolverKind::kDense;
        out.push_back({fmt::format("bdf {} dense rtol {}", ToString(jacobian), rtol), n, false});
      }
    }
  }
  for (double step : {0.001, 0.0005}) {
    SimulationParams n = base;
    n.integrator = IntegratorKind::kRk4;
    n.stiff_rk4_step = step;
    out.push_back({fmt::format("rk4 step {} s", step), n, false});
  }
  // The default: the explicit stiff path (rk4_dense at 2 / ρ), or BDF where that step is too
  // small (ResolveRun), one run at a time here.
  out.push_back({"auto", base, true});
  return out;
}

}  // namespace

Status RunPhysicalBenchmark(const PhysicalBenchOptions& o,
                            const std::function<void(const std::string&)>& on_line,
                            PhysicalBenchReport* report) {
  if (Status p = CheckRepeats(o.repeats); !p.ok()) return p;
  const auto say = [&](const std::string& line) {
    if (on_line) on_line(line);
  };
  Scenario base;
  base.simulation.coupling = Coupling::kPhysical;
  base.follower.p_z = o.gain;
  for (double mass : o.masses) {
    Scenario s = base;
    s.payload.mass = mass;
    if (Status p = Validate(s); !p.ok()) return Status::Invalid(p.message());
  }
  say(fmt::format(
      "physical coupling, P_Z = {} rpm/N, one thread, median of {} repeats (ms per run, peak "
      "|Err_z|, its error against CVODE BDF at rtol 1e-10):",
      o.gain, o.repeats));
  Workspace workspace;
  for (FollowerLawKind law :
       {FollowerLawKind::kForce, FollowerLawKind::kFarEnd, FollowerLawKind::kPosition}) {
    for (GripKind grip : {GripKind::kPin, GripKind::kRigid}) {
      for (double mass : o.masses) {
        Scenario s = base;
        s.follower.law = law;
        s.grip.kind = grip;
        s.payload.mass = mass;
        const Model model = BuildModel(s);
        SimulationParams tight = s.simulation;
        tight.integrator = IntegratorKind::kCvode;
        tight.cvode_method = CvodeMethod::kBdf;
        tight.rtol = 1e-10;
        tight.atol = 1e-12;
        const RunResult reference = Simulate(model, tight, workspace);
        say(fmt::format("  {} law, {} grip, {} kg: reference {}{}", ToString(law), ToString(grip),
                        mass, ToString(reference.status),
                        reference.status == RunStatus::kOk
                            ? fmt::format(", peak {:.6f} m", reference.metrics.peak_abs)
                            : fmt::format(" at {} s", reference.end_time)));
        for (const Setting& setting : Settings(s.simulation)) {
          std::vector<double> walls;
          RunResult run;
          for (int k = 0; k < o.repeats; ++k) {
            const auto start = Clock::now();
            run = Simulate(model, setting.numerics, workspace);
            walls.push_back(std::chrono::duration<double>(Clock::now() - start).count());
          }
          PhysicalBenchReport::Row row;
          row.law = ToString(law);
          row.grip = ToString(grip);
          row.integrator = setting.name;
          row.is_default = setting.is_default;
          row.mass = mass;
          row.status = ToString(run.status);
          row.ms_per_run = 1e3 * Median(walls);
          row.rhs_evals = run.stats.rhs_evals + run.stats.jacobian_rhs_evals;
          row.jacobians = run.stats.jacobian_evals;
          row.factorizations = run.stats.linear_setups;
          row.peak_m = run.metrics.peak_abs;
          const bool both = run.status == RunStatus::kOk && reference.status == RunStatus::kOk;
          row.err_vs_reference_m =
              both ? std::abs(run.metrics.peak_abs - reference.metrics.peak_abs) : NAN;
          say(fmt::format(
              "    {:<30}{} {:8.3f} ms  {:7} rhs  {}", setting.name, setting.is_default ? "*" : " ",
              row.ms_per_run, row.rhs_evals,
              both ? fmt::format("{:.6f} m, error {:.1e} m", row.peak_m, row.err_vs_reference_m)
                   : fmt::format("{} at {} s", row.status, run.end_time)));
          report->rows.push_back(row);
        }
      }
    }
  }
  say("  (* the default: simulation.integrator auto)");

  // The default path's throughput: the far_end law on a 5 x 6 grid, 1 thread and N threads.
  Scenario s = base;
  s.follower.law = FollowerLawKind::kFarEnd;
  SweepGrid grid;
  (void)grid.AddAxis({FindParameter("payload.mass"), {1.0, 2.0, 3.0, 4.0, 5.0}});
  (void)grid.AddAxis({FindParameter("follower.p_z"), {40.0, 74.0, 108.0, 142.0, 176.0, 210.0}});
  std::vector<double> one, many;
  for (int k = 0; k < o.repeats; ++k) {
    one.push_back(TimeSweep(s, grid, 1, nullptr));
    many.push_back(TimeSweep(s, grid, o.threads, nullptr));
  }
  report->sweep_runs = grid.size();
  report->sweep_wall_1_thread_s = Median(one);
  report->sweep_wall_s = Median(many);
  const double runs = static_cast<double>(grid.size());
  say(fmt::format(
      "sweep (far_end, pin, masses 1:1:5 x P_Z 40:34:210, default path): {} runs, 1 thread {:.0f} "
      "runs/s ({:.2f} ms per run), {} threads {:.0f} runs/s",
      grid.size(), runs / report->sweep_wall_1_thread_s, 1e3 * report->sweep_wall_1_thread_s / runs,
      o.threads, runs / report->sweep_wall_s));
  return {};
}

std::string PhysicalBenchJson(const PhysicalBenchOptions& o, const PhysicalBenchReport& r) {
  nlohmann::json j;
  j["tool"] = "tandemtune";
  j["version"] = kVersion;
  j["coupling"] = "physical";
  j["p_z"] = o.gain;
  j["repeats"] = o.repeats;
  j["threads"] = o.threads;
  j["runs"] = r.rows;
  j["sweep_runs"] = r.sweep_runs;
  j["sweep_runs_per_s_1_thread"] = static_cast<double>(r.sweep_runs) / r.sweep_wall_1_thread_s;
  j["sweep_runs_per_s"] = static_cast<double>(r.sweep_runs) / r.sweep_wall_s;
  return j.dump(2) + "\n";
}

BenchPlan PlanBench(const BenchRequest& r) {
  BenchPlan plan;
  const auto finish = [&](Status status) {
    plan.status = std::move(status);
    return plan;
  };
  const auto axis = [&](std::string_view field, std::string_view key, const std::string& text,
                        std::vector<double>* values) {
    return ParseAxisText(Field(field), *FindParameter(key), text, values, &plan.warnings)
        .WithField(field);
  };
  if (Status p = CheckRepeats(r.repeats); !p.ok()) {
    return finish(p);
  }
  if (r.json) {
    IoPlan io;
    io.AddOutput(Field("json"), *r.json);
    if (Status p = io.Check(); !p.ok())
      return finish(Status::Invalid(p.message()).WithField("json"));
  }
  if (r.coupling == "physical") {
    if (r.realistic) {
      return finish(Status::InvalidField(
          "realistic", fmt::format("only with {} paper (it measures both couplings' realistic "
                                   "tables)",
                                   Field("coupling"))));
    }
    plan.physical = true;
    PhysicalBenchOptions& bench = plan.physical_options;
    if (r.masses != kDefaultMasses) {
      if (Status s = axis("masses", "payload.mass", r.masses, &bench.masses); !s.ok()) {
        return finish(s);
      }
    }
    if (r.pz != kDefaultGains) {
      std::vector<double> gains;
      if (Status s = axis("pz", "follower.p_z", r.pz, &gains); !s.ok()) return finish(s);
      if (gains.size() != 1) {
        return finish(
            Status::InvalidField("pz", fmt::format("takes one gain with {} physical (got {})",
                                                   Field("coupling"), gains.size())));
      }
      bench.gain = gains[0];
    }
    bench.threads = r.threads;
    bench.repeats = r.repeats;
    return plan;
  }
  if (r.coupling != "paper") {
    return finish(Status::InvalidField(
        "coupling", fmt::format("must be paper or physical (got '{}')", Echo(r.coupling))));
  }
  BenchOptions& bench = plan.paper;
  if (Status s = axis("masses", "payload.mass", r.masses, &bench.masses); !s.ok()) {
    return finish(s);
  }
  if (Status s = axis("pz", "follower.p_z", r.pz, &bench.gains); !s.ok()) return finish(s);
  if (r.pz != kDefaultGains) bench.physical_gains = bench.realistic_physical_gains = bench.gains;
  if (r.masses != kDefaultMasses) bench.realistic_physical_masses = bench.masses;
  bench.threads = r.threads;
  bench.repeats = r.repeats;
  bench.scaling = r.scaling;
  bench.realistic = r.realistic;
  bench.realistic_samples = r.realistic_samples;
  return plan;
}

Status BenchRequest::Validate() const {
  return PlanBench(*this).status;
}

BenchResult RunBench(const BenchPlan& plan,
                     const std::function<void(const std::string&)>& on_line) {
  BenchResult result;
  if (plan.physical) {
    PhysicalBenchReport report;
    result.status = RunPhysicalBenchmark(plan.physical_options, on_line, &report);
    if (result.status.ok()) result.json = PhysicalBenchJson(plan.physical_options, report);
  } else {
    BenchReport report;
    result.status = RunBenchmark(plan.paper, on_line, &report);
    if (result.status.ok()) result.json = BenchJson(plan.paper, report);
  }
  return result;
}

}  // namespace tandemtune
