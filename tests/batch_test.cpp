// Batches of runs (batch.hpp) against the scalar path: every lane's result is Simulate's, bit for
// bit, on the paper and the physical coupling, with effort tracking, rotor limits, held noise,
// runs that diverge, a mix of structures, and a stop.
#include "tandemtune/core/batch.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "tandemtune/core/model.hpp"
#include "tandemtune/core/run_numerics.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/uncertainty.hpp"

namespace tandemtune {
namespace {

bool SameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// Everything a caller of Simulate can see.
void ExpectIdentical(const RunResult& batch, const RunResult& scalar, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(batch.status, scalar.status);
  EXPECT_STREQ(batch.reason, scalar.reason);
  EXPECT_EQ(batch.samples, scalar.samples);
  EXPECT_TRUE(SameBits(batch.end_time, scalar.end_time));
  const Metrics &a = batch.metrics, &b = scalar.metrics;
  for (auto [x, y] : {std::pair{a.peak_abs, b.peak_abs},
                      {a.max, b.max},
                      {a.min, b.min},
                      {a.rms, b.rms},
                      {a.iae, b.iae},
                      {a.final_value, b.final_value},
                      {a.effort, b.effort},
                      {a.peak_rotor_rate, b.peak_rotor_rate},
                      {a.tilt, b.tilt}}) {
    EXPECT_TRUE(SameBits(x, y)) << x << " against " << y;
  }
  EXPECT_EQ(batch.stats.steps, scalar.stats.steps);
  EXPECT_EQ(batch.stats.rhs_evals, scalar.stats.rhs_evals);
  EXPECT_EQ(batch.stats.jacobian_evals, scalar.stats.jacobian_evals);
  EXPECT_EQ(batch.stats.linear_setups, scalar.stats.linear_setups);
  EXPECT_EQ(batch.stats.jacobian_rhs_evals, scalar.stats.jacobian_rhs_evals);
  EXPECT_EQ(batch.saturated, scalar.saturated);
  EXPECT_TRUE(SameBits(batch.step, scalar.step));
  EXPECT_EQ(batch.halvings, scalar.halvings);
}

// Runs the scenarios batched and one by one; returns how many runs went through the kernel.
void ExpectBatchIsScalar(const std::vector<Scenario>& scenarios, std::vector<Model> models = {}) {
  if (models.empty()) {
    for (const Scenario& s : scenarios) models.push_back(BuildModel(s));
  }
  std::vector<RunRequest> runs;
  for (std::size_t i = 0; i < models.size(); ++i) {
    runs.push_back({&models[i], &scenarios[i % scenarios.size()].simulation});
  }
  std::vector<RunResult> batched(runs.size()), replayed(runs.size()), scalar(runs.size());
  Workspace workspace;
  SimulateEach(runs, workspace, batched);
  // Again in the same workspace: held noise now replayed from its records (HeldNoiseRecords).
  SimulateEach(runs, workspace, replayed);
  SimulateEach(runs, workspace, scalar, {}, /*batch=*/false);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    ExpectIdentical(batched[i], scalar[i], "run " + std::to_string(i));
    ExpectIdentical(replayed[i], scalar[i], "replayed run " + std::to_string(i));
    Workspace fresh;  // and SimulateEach's scalar path is Simulate itself
    ExpectIdentical(scalar[i], Simulate(*runs[i].model, *runs[i].numerics, fresh),
                    "scalar " + std::to_string(i));
  }
}

Scenario At(double mass, double pz) {
  Scenario s;
  s.payload.mass = mass;
  s.follower.p_z = pz;
  return s;
}

// The kernel is the widest this CPU runs, as the CPU itself says (its feature flags on x86-64);
// elsewhere there is none and every run goes one at a time.
TEST(Batch, HasTheCpusWidth) {
#if defined(__x86_64__)
  __builtin_cpu_init();
  const bool avx512 = __builtin_cpu_supports("avx512f"), avx2 = __builtin_cpu_supports("avx2");
  EXPECT_EQ(BatchWidth(), avx512 ? 8u : avx2 ? 4u : 2u);
  EXPECT_STREQ(BatchInstructionSet(), avx512 ? "avx512f" : avx2 ? "avx2" : "sse2");
#else
  EXPECT_EQ(BatchWidth(), 1u);
  EXPECT_STREQ(BatchInstructionSet(), "none");
#endif
}

TEST(Batch, PaperRunsAreTheScalarRunsBitForBit) {
  // 2 masses × 11 gains: batches straddle masses and the last is partly filled.
  std::vector<Scenario> scenarios;
  for (double mass : {0.5, 5.0}) {
    for (double pz : {5.0, 40.0, 60.0, 80.0, 100.0, 120.0, 140.0, 160.0, 180.0, 200.0, 210.0}) {
      scenarios.push_back(At(mass, pz));
    }
  }
  scenarios[3].tuning.effort_weight = 1e-3;  // another structure: the sink tracks effort
  scenarios[4].tuning.effort_weight = 1e-3;
  ExpectBatchIsScalar(scenarios);
}

TEST(Batch, DivergedAndTightLimitsAreTheScalarRuns) {
  // One batch of lanes that diverge (a 1.02 m box: the climb leaves it) and lanes that do not:
  // the box is a parameter, so they share the batch; the diverged lanes are rerun alone.
  std::vector<Scenario> scenarios;
  int diverging = 0;
  for (double pz : {100.0, 140.0, 180.0, 220.0, 260.0, 300.0, 340.0, 380.0, 420.0}) {
    Scenario s = At(2.0, pz);
    if (scenarios.size() % 2 == 0) {
      s.simulation.divergence_half_width = 1.02;
      ++diverging;
    }
    scenarios.push_back(s);
  }
  // The models carry their own box; one numerics for all, so that the lanes share a batch.
  std::vector<Model> models;
  for (const Scenario& s : scenarios) models.push_back(BuildModel(s));
  Workspace w;
  int diverged = 0;
  for (const Model& m : models) {
    diverged += Simulate(m, scenarios[1].simulation, w).status == RunStatus::kDiverged ? 1 : 0;
  }
  EXPECT_EQ(diverged, diverging);
  ExpectBatchIsScalar({scenarios[1]}, std::move(models));
}

TEST(Batch, RotorLimitsAndThePositionLawAreTheScalarRuns) {
  std::vector<Scenario> scenarios;
  for (double pz : {60.0, 100.0, 140.0}) {
    Scenario s = At(5.0, pz);
    s.vehicle.rotor_min = 3000, s.vehicle.rotor_max = 9000;  // rk4 at 4 ms, saturating
    scenarios.push_back(s);
  }
  for (double pz : {60.0, 100.0, 140.0}) {
    Scenario s = At(1.0, pz);
    s.follower.law = FollowerLawKind::kPosition;
    scenarios.push_back(s);
  }
  ExpectBatchIsScalar(scenarios);
}

TEST(Batch, PhysicalRunsAreTheScalarRuns) {
  std::vector<Scenario> scenarios;
  for (double pz : {80.0, 200.0}) {
    Scenario s = At(5.0, pz);
    s.simulation.coupling = Coupling::kPhysical;
    s.simulation.integrator = IntegratorKind::kRk4;
    s.simulation.horizon = 3.0;
    // far_end with integral action, by its name, with its own setting
    ASSERT_EQ(ApplyOverride("follower.law", "far_end_integral", &s).message(), "");
    ASSERT_EQ(ApplyOverride("follower.far_end_integral.gain", "60", &s).message(), "");
    scenarios.push_back(s);
  }
  for (FollowerLawKind law : {FollowerLawKind::kFarEnd, FollowerLawKind::kForce}) {
    for (double pz : {80.0, 140.0, 200.0}) {
      Scenario s = At(5.0, pz);
      s.simulation.coupling = Coupling::kPhysical;
      s.simulation.integrator = IntegratorKind::kRk4;
      s.simulation.horizon = 3.0;
      s.follower.law = law;
      scenarios.push_back(s);
    }
  }
  scenarios.back().grip.kind = GripKind::kRigid;
  scenarios.back().simulation.stiff_rk4_step = 0.0005;
  ExpectBatchIsScalar(scenarios);
}

TEST(Batch, MonteCarloSamplesWithHeldNoiseAreTheScalarRuns) {
  Scenario s = At(3.0, 120.0);
  for (auto [key, value] : {std::pair{"uncertainty.thrust_constant", "0.05"},
                            {"disturbance.mass_estimate", "0.1"},
                            {"disturbance.force_sensor.noise", "0.1"},
                            {"disturbance.force_sensor.bandwidth", "50"},
                            {"disturbance.force_sensor.bias", "0.2"},
                            {"disturbance.imu.accel_noise", "0.02"},
                            {"disturbance.leader_position_noise", "0.02"},
                            {"disturbance.wind.mean.x", "1.5"},
                            {"disturbance.wind.turbulence", "0.5"},
                            {"monte_carlo.samples", "11"}}) {
    ASSERT_EQ(ApplyOverride(key, value, &s).message(), "") << key;
  }
  s.simulation.horizon = 4.0;
  std::vector<Model> models;
  for (std::uint64_t k = 0; k < 11; ++k) models.push_back(BuildSampleModel(s, DrawSample(s, k)));
  ASSERT_TRUE(models[0].disturbance.held);
  ExpectBatchIsScalar({s}, std::move(models));
}

// Lanes of one sample at several gains and masses draw its noise once (SameHeldNoise): mixed with
// lanes of other samples, with the drift (whose start differs by sample), each is its scalar run.
TEST(Batch, LanesOfOneSampleShareItsNoiseAndAreTheScalarRuns) {
  std::vector<Scenario> scenarios;
  for (auto [mass, pz] : {std::pair{3.0, 100.0}, {3.0, 140.0}, {1.0, 120.0}, {4.5, 180.0}}) {
    Scenario s = At(mass, pz);
    for (auto [key, value] : {std::pair{"uncertainty.thrust_constant", "0.05"},
                              {"disturbance.force_sensor.noise", "0.1"},
                              {"disturbance.force_sensor.drift", "0.02"},
                              {"disturbance.imu.accel_noise", "0.02"},
                              {"disturbance.wind.turbulence", "0.5"},
                              {"monte_carlo.samples", "3"}}) {
      ASSERT_EQ(ApplyOverride(key, value, &s).message(), "") << key;
    }
    s.simulation.horizon = 3.0;
    scenarios.push_back(s);
  }
  // Sample by sample across the points, as a sweep's chunk runs them, then one point's samples.
  std::vector<Model> models;
  std::vector<Scenario> order;
  for (std::uint64_t k = 0; k < 3; ++k) {
    for (const Scenario& s : scenarios) {
      models.push_back(BuildSampleModel(s, DrawSample(s, k)));
      order.push_back(s);
    }
  }
  for (std::uint64_t k = 0; k < 3; ++k) {
    models.push_back(BuildSampleModel(scenarios[1], DrawSample(scenarios[1], k)));
    order.push_back(scenarios[1]);
  }
  ASSERT_TRUE(models[0].disturbance.held);
  EXPECT_TRUE(SameHeldNoise(models[0].disturbance, models[1].disturbance));
  EXPECT_FALSE(SameHeldNoise(models[0].disturbance, models[4].disturbance));
  ExpectBatchIsScalar(order, std::move(models));
}

TEST(Batch, AStopStopsEveryLane) {
  std::vector<Scenario> scenarios(5, At(2.0, 140.0));
  std::vector<Model> models;
  std::vector<RunRequest> runs;
  for (const Scenario& s : scenarios) models.push_back(BuildModel(s));
  for (std::size_t i = 0; i < models.size(); ++i)
    runs.push_back({&models[i], &scenarios[i].simulation});
  const std::atomic<bool> stop{true};
  std::vector<RunResult> results(runs.size());
  Workspace workspace;
  SimulateEach(runs, workspace, results, StopToken(&stop));
  for (const RunResult& r : results) EXPECT_EQ(r.status, RunStatus::kStopped);
}

}  // namespace
}  // namespace tandemtune

namespace tandemtune {
namespace {

Scenario Physical(double mass, const char* law, const char* grip) {
  Scenario s;
  s.payload.mass = mass;
  for (auto [key, value] :
       {std::pair{"simulation.coupling", "physical"}, {"follower.law", law}, {"grip.kind", grip}}) {
    EXPECT_EQ(ApplyOverride(key, value, &s).message(), "") << key;
  }
  return s;
}

TEST(ResolveRun, TheStiffPathStepsAtItsFactorOverTheFastestModeOrGoesToBdf) {
  Scenario s = Physical(5.0, "far_end", "pin");
  const SimulationParams r = ResolveRun(BuildModel(s), s.simulation);
  ASSERT_EQ(r.integrator, IntegratorKind::kRk4Dense);
  // ρ ≈ 210 /s at 5 kg (docs/physical.md): h ≈ 2/210 s, the step count a multiple of 16.
  const double steps = s.simulation.horizon / r.dense_step;
  EXPECT_NEAR(steps, std::round(steps), 1e-9);
  EXPECT_EQ(std::fmod(std::round(steps), 16.0), 0.0);
  EXPECT_GT(r.dense_step, 0.0085);
  EXPECT_LE(r.dense_step, 2.0 / 200.0);
  // A rigid grip's torsion (2.6e4 /s) and a 0.25 kg pin (2280 /s) are below stiff_min_step.
  for (const Scenario& fast : {Physical(5.0, "far_end", "rigid"), Physical(0.25, "force", "pin")}) {
    EXPECT_EQ(ResolveRun(BuildModel(fast), fast.simulation).integrator, IntegratorKind::kCvode);
  }
  Scenario bdf = s;
  bdf.simulation.stiff_method = StiffMethod::kBdf;
  EXPECT_EQ(ResolveRun(BuildModel(bdf), bdf.simulation).integrator, IntegratorKind::kCvode);
  Scenario paper;
  EXPECT_EQ(ResolveRun(BuildModel(paper), paper.simulation), ResolveIntegrator(paper));
}

// Samples that depart in a batch on the fixed-step path (the beam tilts past its limit on the
// physical coupling; a gain too high diverges on the paper one) get their first attempt from the
// kernel and their halved-step checks in batches of their own: each is its scalar run, reason,
// samples, end time, step, halvings and counters included.
TEST(Batch, DepartingSamplesAndTheirStepDoublingChecksAreTheScalarRuns) {
  std::vector<Scenario> scenarios;
  // (coupling, P_Z, p_x): a follower whose horizontal gain is about forty times the default's rolls
  // over within about two seconds.
  for (auto [coupling, pz, px] : {std::tuple{"physical", 100.0, "0.08"},
                                  {"physical", 200.0, "0.08"},
                                  {"paper", 150.0, "0.08"},
                                  {"paper", 150.0, "3"}}) {
    Scenario s = At(5.0, pz);
    for (auto [key, value] : {std::pair{"simulation.coupling", coupling},
                              {"follower.p_x", px},
                              {"uncertainty.thrust_constant", "0.05"},
                              {"disturbance.mass_estimate", "0.1"},
                              {"disturbance.force_sensor.noise", "0.1"},
                              {"disturbance.force_sensor.bias", "0.2"},
                              {"disturbance.imu.accel_noise", "0.02"},
                              {"vehicle.rotor_min", "3000"},
                              {"vehicle.rotor_max", "10000"},
                              {"monte_carlo.samples", "6"}}) {
      ASSERT_EQ(ApplyOverride(key, value, &s).message(), "") << key;
    }
    if (s.simulation.coupling == Coupling::kPhysical) {
      ASSERT_EQ(ApplyOverride("follower.law", "far_end", &s).message(), "");
      ASSERT_EQ(ApplyOverride("grip.kind", "pin", &s).message(), "");
    }
    scenarios.push_back(s);
  }
  std::vector<Model> models;
  std::vector<Scenario> order;
  for (const Scenario& s : scenarios) {
    for (std::uint64_t k = 0; k < 6; ++k) {
      models.push_back(BuildSampleModel(s, DrawSample(s, k)));
      order.push_back(s);
    }
  }
  std::map<RunStatus, int> statuses;
  int retried = 0;
  Workspace w;
  for (std::size_t i = 0; i < models.size(); ++i) {
    const RunResult r = Simulate(models[i], order[i].simulation, w);
    ++statuses[r.status];
    retried += r.halvings > 0 ? 1 : 0;
  }
  EXPECT_GT(statuses[RunStatus::kTilted], 0);
  EXPECT_GT(statuses[RunStatus::kDiverged], 0);
  EXPECT_GT(statuses[RunStatus::kOk], 0);
  EXPECT_GT(retried, 0);
  ExpectBatchIsScalar(order, std::move(models));
}

// Runs that track the beam's tilt (tuning.tilt_weight > 0) batch on both couplings, on the dense
// path (the tilt read from the whole interpolated sample) and under held noise (rk4).
TEST(Batch, RunsThatTrackTheTiltAreTheScalarRuns) {
  std::vector<Scenario> scenarios;
  for (double pz : {60.0, 120.0, 180.0}) {
    Scenario s = At(4.0, pz);
    s.tuning.tilt_weight = 0.5;
    scenarios.push_back(s);  // paper, rk4_dense
  }
  for (double pz : {80.0, 160.0}) {
    Scenario s = Physical(4.0, "far_end", "pin");
    s.follower.p_z = pz;
    s.simulation.horizon = 4.0;
    s.tuning.tilt_weight = 0.5;
    scenarios.push_back(s);  // physical, the explicit stiff rk4_dense
  }
  for (const char* coupling : {"paper", "physical"}) {
    Scenario s = At(2.0, 120.0);
    for (auto [key, value] : {std::pair{"simulation.coupling", coupling},
                              {"tuning.tilt_weight", "0.5"},
                              {"disturbance.force_sensor.noise", "0.2"},
                              {"uncertainty.thrust_constant", "0.05"},
                              {"monte_carlo.samples", "5"},
                              {"simulation.horizon", "3"}}) {
      ASSERT_EQ(ApplyOverride(key, value, &s).message(), "") << key;
    }
    if (s.simulation.coupling == Coupling::kPhysical) {
      ASSERT_EQ(ApplyOverride("follower.law", "far_end", &s).message(), "");
      ASSERT_EQ(ApplyOverride("grip.kind", "pin", &s).message(), "");
    }
    scenarios.push_back(s);  // held noise, rk4
  }
  Workspace w;
  for (const Scenario& s : scenarios) {
    const Model m = BuildModel(s);
    const SimulationParams resolved = ResolveRun(m, s.simulation);
    EXPECT_TRUE(Batchable(m, resolved));
    const RunResult r = Simulate(m, s.simulation, w);
    ASSERT_EQ(r.status, RunStatus::kOk) << r.reason;
    EXPECT_GT(r.metrics.tilt, 0.0);
    EXPECT_LT(r.metrics.tilt, 0.5);
  }
  // One structure per group, so that each group shares its batches.
  ExpectBatchIsScalar(std::vector(scenarios.begin(), scenarios.begin() + 3));
  ExpectBatchIsScalar(std::vector(scenarios.begin() + 3, scenarios.begin() + 5));
  for (std::size_t i : {5, 6}) {  // five samples of each
    std::vector<Model> models;
    for (std::uint64_t k = 0; k < 5; ++k) {
      models.push_back(BuildSampleModel(scenarios[i], DrawSample(scenarios[i], k)));
    }
    ASSERT_TRUE(models[0].disturbance.held);
    ExpectBatchIsScalar({scenarios[i]}, std::move(models));
  }
}

TEST(Batch, TheExplicitStiffPathIsTheScalarRuns) {
  std::vector<Scenario> scenarios;
  for (double pz : {60.0, 100.0, 140.0, 180.0, 220.0}) {
    Scenario s = Physical(4.0, "far_end", "pin");
    s.follower.p_z = pz;
    s.simulation.horizon = 6.0;
    scenarios.push_back(s);
  }
  ASSERT_EQ(ResolveRun(BuildModel(scenarios[0]), scenarios[0].simulation).integrator,
            IntegratorKind::kRk4Dense);
  ExpectBatchIsScalar(scenarios);
}

}  // namespace
}  // namespace tandemtune

namespace tandemtune {
namespace {

// A kernel file is compiled for its instruction set. Code of it that the linker could pick for
// another file (a weak or unique symbol: an inline function or a template instantiation) must
// depend on its batch type, or a machine without that instruction set would run it.
TEST(BatchKernels, ShareNoCodeWithTheRestOfTheProgram) {
  std::string objects = TANDEMTUNE_CORE_OBJECTS;
  int kernels = 0;
  for (std::size_t start = 0; start < objects.size();) {
    const std::size_t end = std::min(objects.find(':', start), objects.size());
    const std::string path = objects.substr(start, end - start);
    start = end + 1;
    if (path.find("batch_avx") == std::string::npos) continue;
    ++kernels;
    FILE* nm = ::popen(("nm -C --defined-only '" + path + "'").c_str(), "r");
    ASSERT_NE(nm, nullptr);
    char line[4096];
    int shared = 0;
    while (std::fgets(line, sizeof line, nm) != nullptr) {
      const std::string l = line;
      if (l.size() < 20 || (l[17] != 'W' && l[17] != 'V' && l[17] != 'u')) continue;
      ++shared;
      const bool data = l.find("typeinfo") != std::string::npos ||
                        l.find("DW.ref.__gxx_personality_v0") != std::string::npos;
      EXPECT_TRUE(data || l.find("xsimd::") != std::string::npos) << path << ": " << l;
    }
    EXPECT_EQ(::pclose(nm), 0) << path;
    EXPECT_GT(shared, 0) << path;  // the kernel's own instantiations are there
  }
  EXPECT_EQ(kernels, 2);
}

}  // namespace
}  // namespace tandemtune

namespace tandemtune {
namespace {

long Ulps(double a, double b) {
  std::int64_t x, y;
  std::memcpy(&x, &a, sizeof x);
  std::memcpy(&y, &b, sizeof y);
  if ((x < 0) != (y < 0)) return a == b ? 0 : 1L << 40;
  return std::abs(x - y);
}

// lanes.hpp's sine and cosine: within 2 ulp of the C library's, the C library's own beyond the
// reduced range, and every batch lane the double's bits.
TEST(SinCos, IsTheCLibrarysWithinTwoUlpAndTheBatchIsTheDouble) {
  using B = xsimd::batch<double>;
  long worst = 0;
  alignas(64) double xs[B::size], ss[B::size], cs[B::size];
  for (int i = -200000; i <= 200000; i += static_cast<int>(B::size)) {
    for (std::size_t j = 0; j < B::size; ++j) xs[j] = (i + static_cast<int>(j)) * 3.3e-4;
    B s, c;
    lanes::SinCos(B::load_aligned(xs), s, c);
    s.store_aligned(ss), c.store_aligned(cs);
    for (std::size_t j = 0; j < B::size; ++j) {
      double s1, c1;
      lanes::SinCos(xs[j], s1, c1);
      ASSERT_TRUE(SameBits(s1, ss[j]) && SameBits(c1, cs[j])) << xs[j];
      worst = std::max({worst, Ulps(s1, std::sin(xs[j])), Ulps(c1, std::cos(xs[j]))});
    }
  }
  EXPECT_LE(worst, 2);
  for (double x : {1e6, -3e7, std::numeric_limits<double>::infinity()}) {
    double s, c;
    lanes::SinCos(x, s, c);
    EXPECT_TRUE(SameBits(s, std::sin(x)) || (std::isnan(s) && std::isnan(std::sin(x)))) << x;
    EXPECT_TRUE(SameBits(c, std::cos(x)) || (std::isnan(c) && std::isnan(std::cos(x)))) << x;
  }
}

}  // namespace
}  // namespace tandemtune
