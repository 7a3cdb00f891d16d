// The scenario, its schema and its YAML form (docs/scenario.md).
#include "tandemtune/core/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/scenario_yaml.hpp"

namespace tandemtune {
namespace {

TEST(Scenario, DefaultsAreTheValidPaperScenario) {
  const Scenario s;
  EXPECT_EQ(Validate(s).message(), "");
  EXPECT_EQ(s.payload.mass, 5.0);
  EXPECT_EQ(s.follower.p_z, 200.0);
  EXPECT_EQ(s.simulation.horizon, 15.0);
  EXPECT_EQ(s.simulation.output_step, 0.004);
  EXPECT_EQ(s.simulation.rk4_step, 0.004);
}

TEST(Schema, KeysAreUniqueAndEveryGroupIsContiguous) {
  std::set<std::string> keys, closed_groups;
  std::string previous_group;
  for (const ParameterInfo& p : ScenarioParameters()) {
    EXPECT_TRUE(keys.insert(std::string(p.key)).second) << p.key;
    const std::string key(p.key);
    const std::string group = key.substr(0, key.find('.') == std::string::npos ? 0 : key.find('.'));
    if (group != previous_group) {
      EXPECT_EQ(closed_groups.count(group), 0u) << "group reopened at " << key;
      closed_groups.insert(previous_group);
      previous_group = group;
    }
    ASSERT_NE(p.get, nullptr);
    ASSERT_NE(p.set, nullptr);
    EXPECT_FALSE(p.description.empty()) << p.key;
  }
}

TEST(Schema, EveryParameterCanBeSetAndReadBack) {
  for (const ParameterInfo& p : ScenarioParameters()) {
    Scenario s;
    const double value = p.type == ParamType::kChoice
                             ? std::fmod(p.get(s) + 1.0, static_cast<double>(p.Choices().size()))
                             : p.get(s) + 1.0;
    p.set(s, value);
    EXPECT_EQ(p.get(s), value) << p.key;
    if (p.type != ParamType::kChoice || p.Choices().size() > 1) {
      EXPECT_FALSE(s == Scenario()) << p.key << " is not wired to its own field";
    }
  }
}

// Setting one key changes no other key's value: two keys wired to one field (which the test above
// cannot see, each key reading back what it set) would each move the other.
TEST(Schema, NoTwoKeysShareAField) {
  const Scenario defaults;
  const auto params = ScenarioParameters();
  for (const ParameterInfo& p : params) {
    if (p.type == ParamType::kChoice && p.Choices().size() < 2) continue;
    Scenario s;
    p.set(s, p.type == ParamType::kChoice
                 ? std::fmod(p.get(s) + 1.0, static_cast<double>(p.Choices().size()))
                 : p.get(s) + 1.0);
    for (const ParameterInfo& q : params) {
      if (&q == &p) continue;
      const double before = q.get(defaults), after = q.get(s);
      EXPECT_TRUE(after == before || (std::isnan(after) && std::isnan(before)))
          << "setting " << p.key << " changed " << q.key;
    }
  }
}

TEST(ScenarioYaml, DefaultRoundTripsToIdenticalValues) {
  const Scenario defaults;
  Scenario read;
  read.payload.mass = 1.0;  // must be overwritten by the file
  ASSERT_EQ(ApplyScenarioYaml(ScenarioToYaml(defaults), &read).message(), "");
  EXPECT_TRUE(read == defaults);
}

TEST(ScenarioYaml, EveryValueRoundTripsBitForBit) {
  Scenario s;
  s.payload.mass = 0.1 + 0.2;  // 0.30000000000000004
  s.vehicle.thrust_constant = 1.0 / 3.0 * 1e-6;
  s.follower.p_z = 123.456789012345678;
  s.simulation.integrator = IntegratorKind::kCvode;
  s.simulation.cvode_max_order = 5;
  s.attitude.gain_mode = AttitudeGainMode::kExplicit;
  s.attitude.explicit_gains = {1.5, 0.25, 1.5, 0.25, 3.0, 1.0};
  s.manoeuvre.target = {-1.0 / 7.0, 2.0, 1e-300};
  ASSERT_EQ(Validate(s).message(), "");
  Scenario read;
  ASSERT_EQ(ApplyScenarioYaml(ScenarioToYaml(s), &read).message(), "");
  EXPECT_TRUE(read == s);
  EXPECT_EQ(ScenarioToYaml(read), ScenarioToYaml(s));
}

TEST(ScenarioYaml, PartialFileChangesOnlyWhatItNames) {
  Scenario s;
  ASSERT_EQ(ApplyScenarioYaml("payload:\n  mass: 2.5\nfollower:\n  p_z: 140\n", &s).message(), "");
  Scenario expected;
  expected.payload.mass = 2.5;
  expected.follower.p_z = 140;
  EXPECT_TRUE(s == expected);
  ASSERT_EQ(ApplyScenarioYaml("", &s).message(), "");
  EXPECT_TRUE(s == expected);
  // Brackets in a comment are not nesting.
  ASSERT_EQ(
      ApplyScenarioYaml("payload:\n  mass: 2.5  # [[[[[[[[[[[[[[[[[[ a comment\n", &s).message(),
      "");
}

// Each bad input gets one line naming the key (with its line) and the bound; the scenario is left
// as it was.
struct BadYaml {
  const char* text;
  const char* message;
};

void PrintTo(const BadYaml& c, std::ostream* os) {
  *os << c.message;
}

class ScenarioYamlRejects : public ::testing::TestWithParam<BadYaml> {};

TEST_P(ScenarioYamlRejects, WithAMessageNamingTheKeyAndTheBound) {
  Scenario s;
  const Scenario before = s;
  EXPECT_EQ(ApplyScenarioYaml(GetParam().text, &s).message(), GetParam().message);
  EXPECT_TRUE(s == before);
}

INSTANTIATE_TEST_SUITE_P(
    BadInputs, ScenarioYamlRejects,
    ::testing::Values(
        BadYaml{"payload: {mass: 1\n", "line 2: malformed YAML: end of map flow not found"},
        BadYaml{"payload:\n  weight: 1\n", "line 2: payload.weight: unknown key"},
        BadYaml{"folower:\n  p_z: 1\n", "line 1: folower: unknown key"},
        BadYaml{"follower:\n  p_z: fast\n", "line 2: follower.p_z: expected a number, got 'fast'"},
        BadYaml{"follower:\n  p_z: [1, 2]\n",
                "line 2: follower.p_z: expected a single value, got a sequence"},
        BadYaml{"follower: 3\n", "line 1: follower: expected a mapping of its parameters"},
        BadYaml{"follower:\n  p_z:\n", "line 2: follower.p_z: missing value"},
        BadYaml{"follower:\n  p_z: .nan\n", "line 2: follower.p_z: expected a number, got '.nan'"},
        BadYaml{"follower:\n  p_z: nan\n",
                "line 2: follower.p_z: must be a finite number (got nan)"},
        BadYaml{"follower:\n  p_z: inf\n",
                "line 2: follower.p_z: must be a finite number (got inf)"},
        BadYaml{"follower:\n  p_z: 1e999\n",
                "line 2: follower.p_z: '1e999' is out of the range of a double"},
        BadYaml{"follower:\n  p_z: 0\n", "line 2: follower.p_z: must be in (0, 1e9] (got 0)"},
        BadYaml{"payload:\n  mass: -1\n", "line 2: payload.mass: must be in [0, 200] (got -1)"},
        BadYaml{"vehicle:\n  rotor_time_constant: -0.03\n",
                "line 2: vehicle.rotor_time_constant: must be in [1e-4, 2] (got -0.03)"},
        BadYaml{"simulation:\n  rk4_step: -0.004\n",
                "line 2: simulation.rk4_step: must be in [1e-12, 100] (got -0.004)"},
        BadYaml{"simulation:\n  cvode_max_order: 2.5\n",
                "line 2: simulation.cvode_max_order: must be a whole number (got 2.5)"},
        BadYaml{"simulation:\n  cvode_max_order: 13\n",
                "line 2: simulation.cvode_max_order: must be in [1, 12] (got 13)"},
        BadYaml{"simulation:\n  integrator: euler\n",
                "line 2: simulation.integrator: must be one of rk4 | cvode | rk4_dense | auto | "
                "dp5 | dopri5 | dirk (got "
                "'euler')"},
        BadYaml{"simulation:\n  output_step: 15\n",
                "simulation.output_step: must be smaller than simulation.horizon = 15 (got 15)"},
        BadYaml{"simulation:\n  output_step: 0.007\n",
                "simulation.output_step: must divide simulation.horizon = 15 into whole steps "
                "(got 0.007)"},
        BadYaml{"simulation:\n  integrator: rk4\n  rk4_step: 0.003\n",
                "simulation.rk4_step: must divide simulation.output_step = 0.004 into whole steps "
                "(got 0.003)"},
        BadYaml{"payload:\n  mass: 1\npayload:\n  mass: 2\n", "line 3: payload: given twice"},
        BadYaml{"- 1\n- 2\n", "line 1: expected a mapping of scenario parameters"},
        BadYaml{"a: [[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]\n",
                "line 1: nested too deeply for a scenario"},
        BadYaml{"attitude:\n  gains: explicit\n",
                "attitude.explicit.kp_roll: must be > 0 when attitude.gains = explicit (got 0)"}));

TEST(ScenarioOverride, UsesTheSchemaAndItsBounds) {
  Scenario s;
  EXPECT_EQ(ApplyOverride("follower.p_z", "120", &s).message(), "");
  EXPECT_EQ(s.follower.p_z, 120.0);
  EXPECT_EQ(ApplyOverride("follower.pz", "120", &s).message(), "follower.pz: unknown parameter");
  EXPECT_EQ(ApplyOverride("payload.mass", "-2", &s).message(),
            "payload.mass: must be in [0, 200] (got -2)");
  EXPECT_EQ(ApplyOverride("simulation.integrator", "cvode", &s).message(), "");
  EXPECT_EQ(s.simulation.integrator, IntegratorKind::kCvode);
}

}  // namespace
}  // namespace tandemtune

namespace {
// A whole number too large for a long long is echoed as the number it is, not as a wrapped cast.
TEST(Schema, AWholeNumberBeyondALongLongIsEchoedAsItIs) {
  double v = 0.0;
  EXPECT_EQ(tandemtune::ParseValue(*tandemtune::FindParameter("monte_carlo.samples"),
                                   "99999999999999999999", &v)
                .message(),
            "must be in [1, 100000] (got 1e+20)");
  EXPECT_EQ(
      tandemtune::ParseValue(*tandemtune::FindParameter("monte_carlo.seed"), "1e30", &v).message(),
      "must be in [0, 2147483647] (got 1e+30)");
  EXPECT_EQ(
      tandemtune::ParseValue(*tandemtune::FindParameter("monte_carlo.seed"), "-1e19", &v).message(),
      "must be in [0, 2147483647] (got -1e+19)");
}
}  // namespace
