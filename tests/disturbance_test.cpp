// Disturbances of a Monte Carlo sample (docs/model.md §11): the held noise's spectra, the Dryden
// gusts' variance and correlation, and what the disturbances do to the closed loop.
#include "tandemtune/core/disturbance.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <complex>
#include <vector>

#include "tandemtune/core/model.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/core/uncertainty.hpp"

namespace tandemtune {
namespace {

// A sample's disturbance model with the scenario's keys.
DisturbanceModel SampleDisturbance(const Scenario& s, std::uint64_t sample = 0) {
  PlantSample p;
  p.index = sample;
  return BuildSampleModel(s, p).disturbance;
}

// The sequence of one input component over n intervals.
template <class Pick>
std::vector<double> Sequence(const DisturbanceModel& d, std::size_t n, Pick pick) {
  DisturbanceGenerator g;
  g.Reset(d);
  std::vector<double> y(n);
  for (std::size_t k = 0; k < n; ++k) y[k] = pick(g.Advance(k));
  return y;
}

double Variance(const std::vector<double>& y) {
  double s = 0, ss = 0;
  for (double v : y) s += v, ss += v * v;
  const double n = static_cast<double>(y.size());
  return ss / n - (s / n) * (s / n);
}

// The sample autocorrelation at lag j, normalised by the variance.
double Correlation(const std::vector<double>& y, std::size_t j) {
  double mean = 0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(y.size());
  double c = 0;
  for (std::size_t k = 0; k + j < y.size(); ++k) c += (y[k] - mean) * (y[k + j] - mean);
  return c / static_cast<double>(y.size() - j) / Variance(y);
}

// Welch's estimate of the power at frequency f [Hz]: the mean of |DFT|² over segments of m.
double Power(const std::vector<double>& y, double f, double step, std::size_t m) {
  double total = 0;
  std::size_t segments = 0;
  for (std::size_t start = 0; start + m <= y.size(); start += m, ++segments) {
    std::complex<double> sum = 0;
    for (std::size_t k = 0; k < m; ++k) {
      sum += y[start + k] * std::polar(1.0, -2.0 * M_PI * f * step * static_cast<double>(k));
    }
    total += std::norm(sum);
  }
  return total / static_cast<double>(segments);
}

TEST(HeldNoise, TheForceNoiseHasItsStandardDeviationAndBandwidth) {
  Scenario s;
  s.disturbance.force_sensor.noise = 0.3;       // N
  s.disturbance.force_sensor.bandwidth = 10.0;  // Hz
  const DisturbanceModel d = SampleDisturbance(s);
  const double step = s.simulation.output_step;
  const std::size_t n = 400000;  // 1600 s at 250 Hz
  for (int axis = 0; axis < 3; ++axis) {
    const std::vector<double> y = Sequence(d, n, [axis](const DisturbanceInputs& in) {
      return in.Of<dynamics::ForceSensorError>()[axis];
    });
    // σ within 2 %: the AR(1) estimate's standard error is about √((1+φ²)/(1−φ²)/(2n)) ≈ 0.5 %.
    EXPECT_NEAR(std::sqrt(Variance(y)), 0.3, 0.3 * 0.02) << axis;
    const double phi = std::exp(-2.0 * M_PI * 10.0 * step);
    for (std::size_t lag : {1u, 5u, 20u}) {
      EXPECT_NEAR(Correlation(y, lag), std::pow(phi, lag), 0.02) << axis << " lag " << lag;
    }
    // The spectrum: a first-order low-pass sampled, S(f) ∝ 1/(1 − 2φ cos 2πfΔ + φ²). At the
    // bandwidth it is half of S(0) within the sampling's correction, and the measured ratios
    // agree with it within 10 % (400 segments of 1000: a 5 % standard error per estimate).
    const auto shape = [&](double f) {
      return 1.0 / (1.0 - 2.0 * phi * std::cos(2.0 * M_PI * f * step) + phi * phi);
    };
    const double f0 = 1.0 / (1000 * step);  // the first bin above 0
    const double p0 = Power(y, f0, step, 1000);
    for (double f : {10.0, 30.0}) {
      const double measured = Power(y, f, step, 1000) / p0;
      EXPECT_NEAR(measured / (shape(f) / shape(f0)), 1.0, 0.1) << f << " Hz";
    }
    EXPECT_NEAR(shape(10.0) / shape(0.0), 0.5, 0.03);  // the bandwidth is the half-power point
  }
}

TEST(HeldNoise, WhiteNoiseIsUncorrelatedFromIntervalToInterval) {
  Scenario s;
  s.disturbance.imu.accel_noise = 0.05;
  s.disturbance.leader_position_noise = 0.02;
  s.disturbance.force_sensor.noise = 0.1;  // bandwidth 0: white
  const DisturbanceModel d = SampleDisturbance(s);
  const std::size_t n = 200000;
  const auto accel = Sequence(
      d, n, [](const DisturbanceInputs& in) { return in.Of<dynamics::AccelerometerError>()[2]; });
  const auto gps = Sequence(
      d, n, [](const DisturbanceInputs& in) { return in.Of<dynamics::LeaderPositionNoise>()[0]; });
  const auto force = Sequence(
      d, n, [](const DisturbanceInputs& in) { return in.Of<dynamics::ForceSensorError>()[1]; });
  EXPECT_NEAR(std::sqrt(Variance(accel)), 0.05, 0.05 * 0.02);
  EXPECT_NEAR(std::sqrt(Variance(gps)), 0.02, 0.02 * 0.02);
  EXPECT_NEAR(std::sqrt(Variance(force)), 0.1, 0.1 * 0.02);
  for (const auto* y : {&accel, &gps, &force}) EXPECT_NEAR(Correlation(*y, 1), 0.0, 0.015);
}

TEST(HeldNoise, TheDrydenGustsHaveTheirVarianceAndCorrelationLength) {
  Scenario s;
  s.disturbance.wind.turbulence = 1.5;         // m/s
  s.disturbance.wind.mean = {20.0, 0.0, 0.0};  // V = 20 m/s: τ_u = τ_v = 1.83 s, τ_w = 0.25 s
  s.disturbance.wind.drag = 0.1;
  const DisturbanceModel d = SampleDisturbance(s);
  const double step = s.simulation.output_step, v = 20.0;
  const std::size_t n = 2000000;  // 8000 s: over 4000 correlation times of u
  const double taus[3] = {36.6 / v, 36.6 / v, 5.0 / v};
  for (int axis = 0; axis < 3; ++axis) {
    const auto y = Sequence(
        d, n, [axis](const DisturbanceInputs& in) { return in.Of<dynamics::WindDrag>()[axis]; });
    // σ within 5 % (the estimate's standard error is √(2τ/T) ≈ 2 % for u and v).
    EXPECT_NEAR(std::sqrt(Variance(y)), 1.5, 1.5 * 0.05) << axis;
    // The correlation one time constant (one scale length of flow) later: e^{−1} for u, and
    // (1 − 1/2) e^{−1} for the transverse v and w; and the integral length ∫R/σ² dξ over the
    // first five lengths.
    const double tau = taus[axis];
    const auto lag = static_cast<std::size_t>(std::llround(tau / step));
    const double expected = axis == 0 ? std::exp(-1.0) : 0.5 * std::exp(-1.0);
    EXPECT_NEAR(Correlation(y, lag), expected, 0.03) << axis;
    // The trapezoid rule over 100 lags.
    const std::size_t stride = lag / 20;
    double length = 0, previous = 1.0;
    for (std::size_t j = stride; j <= 100 * stride; j += stride) {
      const double r = Correlation(y, j);
      length += 0.5 * (previous + r) * static_cast<double>(stride) * step * v;
      previous = r;
    }
    // ∫_0^ξ R/σ² over the ξ = u L integrated (about five lengths).
    const double scale_length = axis == 2 ? 5.0 : 36.6;
    const double u = static_cast<double>(100 * stride) * step * v / scale_length;
    const double e = std::exp(-u);
    const double length_expected =
        scale_length * (axis == 0 ? 1.0 - e : (1.0 - e) - 0.5 * (1.0 - (1.0 + u) * e));
    EXPECT_NEAR(length / length_expected, 1.0, 0.12) << axis;
  }
}

// The closed loop of sample `sample` of scenario s.
Model Truth(const Scenario& s, std::uint64_t sample = 0) {
  PlantSample p;
  p.index = sample;
  return BuildSampleModel(s, p);
}

TEST(Wind, AMeanWindPushesTheLeaderDownwindByTheDragOverItsPositionGain) {
  // In steady state the leader's outer loop (M12) holds the drag c w̄ with a position error:
  // m kP (p − r) = c w̄, m the mass its body accelerates.
  Scenario s;
  s.payload.mass = 2.5;
  s.simulation.horizon = 40.0;
  s.disturbance.wind.mean = {3.0, -2.0, 0.0};
  s.disturbance.wind.drag = 0.2;
  const Model m = Truth(s);
  ASSERT_TRUE(m.disturbance.active && m.disturbance.wind && !m.disturbance.held);
  const auto last =
      static_cast<std::size_t>(std::llround(s.simulation.horizon / s.simulation.output_step));
  const std::vector<double> x = StateAtSample(m, s.simulation, last);
  const std::size_t leader = m.layout->leader() + vehicle_state::kPos;
  for (int i = 0; i < 2; ++i) {
    const double expected = 0.2 * s.disturbance.wind.mean[i] / (m.leader.mass * s.leader.kp[i]);
    EXPECT_NEAR(x[leader + i] - s.manoeuvre.target[i], expected, 0.02 * std::abs(expected)) << i;
  }
  // The design model has no wind: the leader ends on its target.
  const std::vector<double> design = StateAtSample(BuildModel(s), s.simulation, last);
  EXPECT_NEAR(design[leader] - s.manoeuvre.target[0], 0.0, 1e-4);
}

TEST(Wind, TheBeamFeelsItsOwnDragInThePhysicalCoupling) {
  Scenario s;
  s.simulation.coupling = Coupling::kPhysical;
  s.follower.law = FollowerLawKind::kFarEnd;
  s.payload.mass = 1.0;
  s.disturbance.wind.mean = {0.0, 0.0, -2.0};  // a downdraft
  s.disturbance.wind.beam_drag = 0.5;          // on the beam alone
  ASSERT_EQ(Validate(s).message(), "");
  const Model m = Truth(s);
  Workspace w;
  const RunResult with = Simulate(m, s.simulation, w);
  const RunResult without = Simulate(BuildModel(s), s.simulation, w);
  ASSERT_EQ(with.status, RunStatus::kOk);
  ASSERT_EQ(without.status, RunStatus::kOk);
  EXPECT_NE(with.metrics.peak_abs, without.metrics.peak_abs);
  // The paper coupling has no beam of its own: the same wind with only a beam drag is refused.
  s.simulation.coupling = Coupling::kPaper;
  s.follower.law = FollowerLawKind::kForce;
  EXPECT_EQ(
      Validate(s).message(),
      "disturbance.wind.drag: a wind acts only through a drag coefficient; set it > 0 (got 0)");
}

Scenario Noisy() {
  Scenario s;
  s.payload.mass = 2.5;
  s.disturbance.force_sensor.noise = 0.2;
  s.disturbance.force_sensor.bandwidth = 50.0;
  s.disturbance.imu.accel_noise = 0.05;
  s.disturbance.leader_position_noise = 0.01;
  s.disturbance.wind.turbulence = 0.5;
  s.disturbance.wind.drag = 0.2;
  return s;
}

TEST(HeldNoise, RK4IntegratesTheHeldInputsToItsOrder) {
  // Held values change only at the samples, which are step boundaries, so RK4 keeps its fourth
  // order on a noisy run: halving the step divides the error by about 16. (Were the last stage
  // of a step to see the next interval's values, the order would fall to one.)
  for (Coupling coupling : {Coupling::kPaper, Coupling::kPhysical}) {
    Scenario s = Noisy();
    s.simulation.coupling = coupling;
    if (coupling == Coupling::kPhysical) s.follower.law = FollowerLawKind::kFarEnd;
    ASSERT_EQ(Validate(s).message(), "");
    const Model m = Truth(s, 3);
    ASSERT_TRUE(m.disturbance.held);
    Workspace w;
    double peak[4];
    for (int i = 0; i < 4; ++i) {
      SimulationParams numerics = s.simulation;
      numerics.rk4_step /= std::pow(2.0, i);
      numerics.stiff_rk4_step /= std::pow(2.0, i);
      const RunResult r = Simulate(m, numerics, w);
      ASSERT_EQ(r.status, RunStatus::kOk);
      peak[i] = r.metrics.peak_abs;
    }
    const double e1 = std::abs(peak[0] - peak[3]), e2 = std::abs(peak[1] - peak[3]);
    EXPECT_LT(e1, 1e-4) << ToString(coupling);
    if (e1 > 1e-9) {
      EXPECT_GT(e1 / e2, 10.0) << ToString(coupling) << " " << e1 << " " << e2;
    }
    EXPECT_NE(peak[0], Simulate(BuildModel(s), s.simulation, w).metrics.peak_abs);
  }
}

TEST(HeldNoise, ARunIsAFunctionOfItsSampleAndSeedAlone) {
  const Scenario s = Noisy();
  Workspace w;
  const RunResult a = Simulate(Truth(s, 5), s.simulation, w);
  const RunResult again = Simulate(Truth(s, 5), s.simulation, w);
  const RunResult other = Simulate(Truth(s, 6), s.simulation, w);
  Scenario reseeded = s;
  reseeded.monte_carlo.seed = 2;
  const RunResult seed2 = Simulate(Truth(reseeded, 5), s.simulation, w);
  ASSERT_EQ(a.status, RunStatus::kOk);
  EXPECT_EQ(a.metrics.peak_abs, again.metrics.peak_abs);
  EXPECT_EQ(a.metrics.rms, again.metrics.rms);
  EXPECT_NE(a.metrics.peak_abs, other.metrics.peak_abs);
  EXPECT_NE(a.metrics.peak_abs, seed2.metrics.peak_abs);
}

// A recorded sequence is the generator's, bit for bit and interval by interval, on the slots
// the sample's disturbances write (the others +0); a second Find is the same record; a longer
// sequence than recorded, and one past the budget, are left to the live generator.
TEST(HeldNoise, ARecordReplaysTheGeneratorsBitsWithinItsBudget) {
  Scenario all = Noisy();
  all.disturbance.force_sensor.drift = 0.02;
  Scenario force = Scenario{};
  force.disturbance.force_sensor.noise = 0.3;
  constexpr std::size_t n = 500, size = DisturbanceInputs::kSize;
  HeldNoiseRecords records;
  for (const auto& [s, active] : {std::pair{&all, size}, std::pair{&force, std::size_t{3}}}) {
    const DisturbanceModel d = Truth(*s, 4).disturbance;
    const HeldNoiseRecord* r = records.Find(d, n);
    ASSERT_NE(r, nullptr);
    EXPECT_EQ(r->active, active);
    EXPECT_EQ(r->intervals, n);
    DisturbanceGenerator g;
    g.Reset(d);
    for (std::size_t k = 0; k < n; ++k) {
      const DisturbanceInputs& in = g.Advance(k);
      double replayed[size] = {};
      for (std::size_t a = 0; a < r->active; ++a) replayed[r->slots[a]] = r->values[k * active + a];
      for (std::size_t i = 0; i < size; ++i) {
        ASSERT_EQ(std::bit_cast<std::uint64_t>(replayed[i]),
                  std::bit_cast<std::uint64_t>(in.values[i]))
            << k << " " << i;
      }
    }
    const std::size_t bytes = records.bytes();
    EXPECT_EQ(records.Find(d, n), r);
    EXPECT_EQ(records.Find(d, n - 1), r);
    EXPECT_EQ(records.Find(d, n + 1), nullptr);
    EXPECT_EQ(records.bytes(), bytes);
  }
  HeldNoiseRecords small(n * size * sizeof(double));  // less than one record and its entry
  EXPECT_EQ(small.Find(Truth(force, 1).disturbance, n), nullptr);
  EXPECT_EQ(small.bytes(), 0u);
}

TEST(HeldNoise, BiasesAreDrawnPerSampleWithinTheirSpread) {
  Scenario s;
  s.disturbance.force_sensor.bias = 0.5;
  s.disturbance.imu.accel_bias = 0.1;
  bool differ = false;
  for (std::uint64_t k = 0; k < 50; ++k) {
    const DisturbanceModel d = SampleDisturbance(s, k);
    EXPECT_TRUE(d.active);
    EXPECT_FALSE(d.held);  // constant: any integrator
    for (int i = 0; i < 3; ++i) {
      EXPECT_LE(std::abs(d.force_bias[i]), 0.5);
      EXPECT_LE(std::abs(d.accel_bias[i]), 0.1);
    }
    differ = differ || d.force_bias[0] != d.force_bias[1];
  }
  EXPECT_TRUE(differ);
  EXPECT_TRUE(IsMonteCarlo(s));
  EXPECT_FALSE(BuildModel(s).disturbance.active);  // the design measures exactly
}

TEST(HeldNoise, TheScenarioRefusesIntegratorsThatCannotHoldIt) {
  Scenario s = Noisy();
  s.simulation.integrator = IntegratorKind::kCvode;
  EXPECT_EQ(Validate(s).message(),
            "simulation.integrator: cvode cannot integrate noise held over each output sample (the "
            "disturbance block's noise or turbulence); use rk4 or auto");
  s.simulation.integrator = IntegratorKind::kRk4Dense;
  EXPECT_NE(Validate(s).message(), "");
  s.simulation.integrator = IntegratorKind::kAuto;
  EXPECT_EQ(ResolveIntegrator(s).integrator, IntegratorKind::kRk4);
  s.simulation.coupling = Coupling::kPhysical;
  EXPECT_EQ(ResolveIntegrator(s).integrator, IntegratorKind::kRk4);
  EXPECT_EQ(ResolveIntegrator(s).rk4_step, s.simulation.stiff_rk4_step);
}

}  // namespace
}  // namespace tandemtune
