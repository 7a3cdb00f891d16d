// The composite objective (docs/model.md §5): w_m J + w_e E + w_t Θ, with the beam's peak tilt Θ
// measured by the metric sink and checked against the time series' own tilt.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tandemtune/core/model.hpp"
#include "tandemtune/core/simulator.hpp"

namespace tandemtune {
namespace {

// Records every state of a run.
class States final : public SampleObserver {
 public:
  void OnSample(std::size_t, double, std::span<const double> x) override {
    states.emplace_back(x.begin(), x.end());
  }
  void Restart() override { states.clear(); }
  std::vector<std::vector<double>> states;
};

TEST(Objective, TheDefaultWeightsGiveTheMetricBitForBit) {
  Metrics m{0.125, 0.125, -0.05, 0.03, 0.4, 0.01};
  m.effort = 250.0;
  m.tilt = 0.06;
  TuningParams t;
  for (MetricKind kind :
       {MetricKind::kPeakAbs, MetricKind::kRms, MetricKind::kIae, MetricKind::kFinalAbs}) {
    t.metric = kind;
    EXPECT_EQ(m.Objective(t), m.Get(kind));
  }
  t.metric = MetricKind::kRms;
  t.metric_weight = 2.0;
  t.effort_weight = 1e-4;
  t.tilt_weight = 0.5;
  EXPECT_DOUBLE_EQ(m.Objective(t), 2.0 * 0.03 + 1e-4 * 250.0 + 0.5 * 0.06);
  t.metric_weight = 0.0;  // the tilt and the effort alone
  EXPECT_DOUBLE_EQ(m.Objective(t), 1e-4 * 250.0 + 0.5 * 0.06);
}

TEST(Objective, ThePeakTiltIsTheLargestTiltOfTheRun) {
  // Paper coupling: the line from the follower to the leader; physical: the beam's own axis, as
  // its beam_tilt_rad signal reports it.
  for (Coupling coupling : {Coupling::kPaper, Coupling::kPhysical}) {
    Scenario s;
    s.payload.mass = 2.5;
    s.tuning.tilt_weight = 0.1;
    s.simulation.coupling = coupling;
    if (coupling == Coupling::kPhysical) s.follower.law = FollowerLawKind::kFarEnd;
    ASSERT_EQ(Validate(s).message(), "");
    const Model model = BuildModel(s);
    ASSERT_TRUE(model.track_tilt);
    Workspace w;
    States states;
    const RunResult r = Simulate(model, s.simulation, w, &states);
    ASSERT_EQ(r.status, RunStatus::kOk);
    const std::vector<SignalInfo>& signals = model.layout->signals();
    std::vector<double> out(signals.size());
    double peak = 0.0;
    for (const std::vector<double>& x : states.states) {
      if (coupling == Coupling::kPhysical) {
        EvaluateSignals(model, x, out);
        for (std::size_t i = 0; i < signals.size(); ++i) {
          if (signals[i].name == "beam_tilt_rad") peak = std::max(peak, std::abs(out[i]));
        }
      } else {
        const std::size_t l = model.layout->leader(), f = model.layout->follower();
        const double dz = x[l + 2] - x[f + 2];
        const double dxy = std::hypot(x[l] - x[f], x[l + 1] - x[f + 1]);
        peak = std::max(peak, std::abs(std::atan(dz / dxy)));
      }
    }
    EXPECT_GT(peak, 0.0);
    EXPECT_NEAR(r.metrics.tilt, peak, 1e-12) << ToString(coupling);
    // Small angles: the paper's tilt is about peak |Err_z| / L_b.
    if (coupling == Coupling::kPaper) {
      EXPECT_NEAR(r.metrics.tilt, r.metrics.peak_abs / s.payload.beam_length, 0.1 * r.metrics.tilt);
    }
    EXPECT_DOUBLE_EQ(r.metrics.Objective(s.tuning), r.metrics.peak_abs + 0.1 * r.metrics.tilt);
    // Unweighted, the run is the same run and reports no tilt.
    s.tuning.tilt_weight = 0.0;
    const RunResult plain = Simulate(BuildModel(s), s.simulation, w);
    EXPECT_EQ(plain.metrics.peak_abs, r.metrics.peak_abs);
    EXPECT_TRUE(std::isnan(plain.metrics.tilt));
  }
}

TEST(Objective, AllZeroWeightsAreRefused) {
  Scenario s;
  s.tuning.metric_weight = 0.0;
  EXPECT_EQ(Validate(s).message(),
            "tuning.metric_weight: the objective's weights (tuning.metric_weight, "
            "tuning.effort_weight, tuning.tilt_weight) are all 0, so every gain would tie");
  s.tuning.tilt_weight = 1.0;
  EXPECT_EQ(Validate(s).message(), "");
}

}  // namespace
}  // namespace tandemtune
