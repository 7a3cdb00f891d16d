// A hover for steady-state checks: `s` with the leader's manoeuvre removed (no step, no progress
// asked), 2.5 kg, P_Z 140 rpm/N, `horizon` seconds, CVODE BDF at tolerances far below the effects
// the tests measure.
#pragma once

#include <gtest/gtest.h>

#include "tandemtune/core/scenario_yaml.hpp"

namespace tandemtune::test_support {

inline Scenario Hover(Scenario s, double horizon) {
  for (const char* key : {"manoeuvre.target.x", "manoeuvre.target.y", "manoeuvre.target.z",
                          "acceptance.min_progress"}) {
    EXPECT_EQ(ApplyOverride(key, "0", &s).message(), "") << key;
  }
  s.payload.mass = 2.5;
  s.follower.p_z = 140.0;
  s.simulation.horizon = horizon;
  s.simulation.integrator = IntegratorKind::kCvode;
  s.simulation.cvode_method = CvodeMethod::kBdf;
  s.simulation.rtol = 1e-10;
  s.simulation.atol = 1e-12;
  EXPECT_EQ(Validate(s).message(), "");
  return s;
}

}  // namespace tandemtune::test_support
