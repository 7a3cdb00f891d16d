// Google Benchmark suite: the right-hand side and one closed-loop run per integrator.
// Run: build/bench/tandemtune_benchmarks --benchmark_repetitions=5
// --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <vector>

#include "tandemtune/core/model.hpp"
#include "tandemtune/core/simulator.hpp"

namespace {

using namespace tandemtune;

void BM_RightHandSide(benchmark::State& state) {
  const Scenario scenario;
  const Model model = BuildModel(scenario);
  // A state in the middle of the climb, where every loop is active.
  std::vector<double> x = StateAtSample(model, scenario.simulation, 500), dx(x.size());
  for (auto _ : state) {
    EvaluateDerivatives(model, x.data(), dx.data());
    benchmark::DoNotOptimize(dx);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RightHandSide);

// One closed-loop run of `scenario` per iteration, on a reused workspace.
void TimeRuns(benchmark::State& state, const Scenario& scenario) {
  const Model model = BuildModel(scenario);
  Workspace workspace;
  for (auto _ : state) {
    const RunResult run = Simulate(model, scenario.simulation, workspace);
    benchmark::DoNotOptimize(run.metrics.peak_abs);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_OneRun(benchmark::State& state, IntegratorKind kind) {
  Scenario scenario;
  scenario.simulation.integrator = kind;
  TimeRuns(state, scenario);
}
BENCHMARK_CAPTURE(BM_OneRun, rk4_dense_30ms, IntegratorKind::kRk4Dense)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_OneRun, rk4_4ms, IntegratorKind::kRk4)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_OneRun, cvode_rtol_1e8, IntegratorKind::kCvode)->Unit(benchmark::kMillisecond);

// One physical run at 5 kg (docs/model.md §9): the stiff path (`auto`: CVODE BDF, with each
// Jacobian and linear solver) and the fixed-step RK4 at its default 1 ms.
void BM_PhysicalRun(benchmark::State& state, IntegratorKind kind, JacobianKind jacobian,
                    FollowerLawKind law, LinearSolverKind linear = LinearSolverKind::kAuto) {
  Scenario scenario;
  scenario.simulation.coupling = Coupling::kPhysical;
  scenario.follower.law = law;
  scenario.follower.p_z = 140.0;
  scenario.simulation.integrator = kind;
  scenario.simulation.cvode_jacobian = jacobian;
  scenario.simulation.cvode_linear_solver = linear;
  TimeRuns(state, scenario);
}
BENCHMARK_CAPTURE(BM_PhysicalRun, far_end_bdf_autodiff, IntegratorKind::kAuto,
                  JacobianKind::kAutodiff, FollowerLawKind::kFarEnd)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PhysicalRun, far_end_bdf_differences, IntegratorKind::kAuto,
                  JacobianKind::kDifferences, FollowerLawKind::kFarEnd)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PhysicalRun, far_end_rk4_1ms, IntegratorKind::kRk4, JacobianKind::kAutodiff,
                  FollowerLawKind::kFarEnd)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PhysicalRun, force_bdf_autodiff, IntegratorKind::kAuto,
                  JacobianKind::kAutodiff, FollowerLawKind::kForce)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PhysicalRun, force_bdf_autodiff_dense, IntegratorKind::kAuto,
                  JacobianKind::kAutodiff, FollowerLawKind::kForce, LinearSolverKind::kDense)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PhysicalRun, position_bdf_autodiff, IntegratorKind::kAuto,
                  JacobianKind::kAutodiff, FollowerLawKind::kPosition)
    ->Unit(benchmark::kMillisecond);

// The verdict guard's own cost per run (docs/performance.md, "The verdict guard"): the numerics
// `auto` resolves, from the loop's spectrum at hover, over the models of a whole grid (20 masses ×
// 35 gains), as a sweep meets them.
void BM_ResolveRun(benchmark::State& state, Coupling coupling) {
  Scenario scenario;
  scenario.simulation.coupling = coupling;
  if (coupling == Coupling::kPhysical) scenario.follower.law = FollowerLawKind::kFarEnd;
  std::vector<Model> models;
  for (int m = 1; m <= 20; ++m) {
    for (int g = 0; g < 35; ++g) {
      scenario.payload.mass = 0.25 * m;
      scenario.follower.p_z = 40.0 + 5.0 * g;
      models.push_back(BuildModel(scenario));
    }
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const SimulationParams resolved = ResolveRun(models[i], scenario.simulation);
    benchmark::DoNotOptimize(resolved.dense_step);
    i = (i + 1) % models.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_CAPTURE(BM_ResolveRun, paper, Coupling::kPaper)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ResolveRun, physical_far_end, Coupling::kPhysical)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
