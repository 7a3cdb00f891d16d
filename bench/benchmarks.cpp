// Google Benchmark suite: the right-hand side and one closed-loop run per integrator.
// Run: build/bench/tandemtune_benchmarks --benchmark_repetitions=5
// --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include "tandemtune/model.hpp"
#include "tandemtune/simulator.hpp"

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

void BM_OneRun(benchmark::State& state, IntegratorKind kind) {
  Scenario scenario;
  scenario.simulation.integrator = kind;
  const Model model = BuildModel(scenario);
  Workspace workspace;
  for (auto _ : state) {
    const RunResult run = Simulate(model, scenario.simulation, workspace);
    benchmark::DoNotOptimize(run.metrics.peak_abs);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_CAPTURE(BM_OneRun, rk4_dense_30ms, IntegratorKind::kRk4Dense)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_OneRun, rk4_4ms, IntegratorKind::kRk4)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_OneRun, cvode_rtol_1e8, IntegratorKind::kCvode)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
