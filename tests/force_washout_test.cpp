// The force law with a washout on its dead-reckoned contact motion (follower_law.hpp,
// docs/model.md §4, M17a): bit for bit the article's law without the leak, and under a constant
// force bias on the paper coupling a bounded rebuilt reference whose offset is the hand
// calculation's, while the follower itself still runs away: the paper coupling's force does not
// depend on the follower, so nothing a force-only law reads tells the bias from a climb.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hover_scenario.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/part_lists.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/simulator.hpp"

namespace tandemtune {
namespace {

using Loop = dynamics::LoopOf<dynamics::PaperCoupling, dynamics::ForceWashoutLaw>;
using Law = dynamics::AdmittanceLaw;
namespace vs = vehicle_state;

void Set(Scenario& s, const char* key, const char* value) {
  ASSERT_EQ(ApplyOverride(key, value, &s).message(), "") << key;
}

struct Samples : SampleObserver {
  std::vector<std::vector<double>> states;
  std::vector<double> times;
  void OnSample(std::size_t, double t, std::span<const double> x) override {
    states.emplace_back(x.begin(), x.end());
    times.push_back(t);
  }
};

TEST(ForceWashout, WithoutTheLeakItIsTheArticlesLawBitForBit) {
  Scenario force, washout;
  Set(washout, "follower.law", "force_washout");
  Set(washout, "follower.force_washout.rate", "0");
  for (double mass : {1.0, 5.0}) {
    force.payload.mass = washout.payload.mass = mass;
    Workspace w;
    const RunResult a = Simulate(BuildModel(force), force.simulation, w);
    const RunResult b = Simulate(BuildModel(washout), washout.simulation, w);
    ASSERT_EQ(a.status, RunStatus::kOk);
    EXPECT_EQ(a.metrics.peak_abs, b.metrics.peak_abs) << mass;
    EXPECT_EQ(a.metrics.iae, b.metrics.iae) << mass;
  }
}

// A hover on the paper coupling with a constant bias b on the force reading's z axis. With the leak
// ω the rebuilt motion settles relative to the follower, u = v_c − v_F → (b/m − a_F)/ω and
// r = p_c − p_F → u/ω, with a_F the follower's own acceleration: bounded, where the article's law
// rebuilds b t²/(2m). But the admittance error e = b (1 + m_v/m) + … stays positive at rest, so
// the follower settles to a constant acceleration instead of a height, that of a free mass pushed
// by b: it runs away all the same.
TEST(ForceWashout, UnderABiasTheReferenceIsBoundedButTheFollowerStillRunsAway) {
  const double b = 0.1, rate = 0.5;
  Scenario s;
  Set(s, "follower.law", "force_washout");
  Set(s, "follower.force_washout.rate", "0.5");
  s = test_support::Hover(s, 60.0);
  Model m = BuildModel(s);
  m.disturbance.active = true;
  m.disturbance.force_bias[2] = b;
  Workspace w;
  Samples seen;
  EXPECT_EQ(Simulate(m, s.simulation, w, &seen).end_time, s.simulation.horizon);
  ASSERT_GE(seen.states.size(), 3u);
  const std::size_t n = seen.states.size();
  const auto at = [&](std::size_t k, std::size_t i) { return seen.states[k][i]; };
  const std::size_t vz = Loop::kFollower + vs::kVel + 2, pz = Loop::kFollower + vs::kPos + 2;
  const std::size_t cv = Loop::kLaw + Law::kContactVel + 2, cp = Loop::kLaw + Law::kContactPos + 2;
  const double a_f = (at(n - 1, vz) - at(n - 3, vz)) / (seen.times[n - 1] - seen.times[n - 3]);
  const double u = at(n - 1, cv) - at(n - 1, vz), r = at(n - 1, cp) - at(n - 1, pz);
  const double a_c = b / m.follower.trim_mass;
  EXPECT_NEAR(u, (a_c - a_f) / rate, 1e-6 * std::abs(a_c / rate));
  EXPECT_NEAR(r, u / rate, 1e-6 * std::abs(a_c / (rate * rate)));
  // The follower accelerates steadily, as a free mass pushed by the phantom force would (a_F within
  // 1 % of b/m), and has left by metres.
  EXPECT_NEAR(a_f, a_c, 0.01 * a_c);
  EXPECT_NEAR((at(n - 1, vz) - at(n - 2, vz)) / (seen.times[n - 1] - seen.times[n - 2]), a_f,
              1e-6 * a_f);
  EXPECT_GT(at(n - 1, pz) - at(0, pz), 1.0);
  RecordProperty("a_F", std::to_string(a_f));
  RecordProperty("climb_m", std::to_string(at(n - 1, pz) - at(0, pz)));
  RecordProperty("r_m", std::to_string(r));
}

}  // namespace
}  // namespace tandemtune
