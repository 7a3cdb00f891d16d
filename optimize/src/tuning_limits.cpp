#include "tandemtune/optimize/tuning_limits.hpp"

#include <cmath>

#include "tandemtune/core/linear_system.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/spectrum.hpp"

namespace tandemtune {

bool EnvelopeGrows(const Metrics& metrics, const AcceptanceParams& limits) {
  return metrics.tail_peak > 0.01 * limits.max_error && metrics.growth > limits.max_growth;
}

Breach ResultBreach(const PointResult& point, const Scenario& scenario) {
  if (point.status != RunStatus::kOk || !std::isfinite(point.objective)) return Breach::kNone;
  if (point.samples_ok < point.samples) return Breach::kSamples;
  if (EnvelopeGrows(point.metrics, scenario.acceptance)) return Breach::kGrowth;
  return Breach::kNone;
}

const char* ToString(Constraint constraint) {
  switch (constraint) {
    case Constraint::kNone:
      return "none";
    case Constraint::kMaxTilt:
      return "max_tilt";
    case Constraint::kMaxRotorRate:
      return "max_rotor_rate";
    case Constraint::kMinPhaseMargin:
      return "min_phase_margin";
  }
  return "?";
}

std::array<double, kConstraints> ConstraintLimits(const TuningParams& t) {
  return {t.constraint_max_tilt, t.constraint_max_rotor_rate, t.constraint_min_phase_margin};
}

bool HasConstraints(const TuningParams& t) {
  for (double limit : ConstraintLimits(t)) {
    if (limit > 0.0) return true;
  }
  return false;
}

Constraint ActiveConstraint(const TuningParams& t, const ConstraintValues& c) {
  const std::array<double, kConstraints> limits = ConstraintLimits(t);
  for (std::size_t i = 0; i < kConstraints; ++i) {
    if (limits[i] > 0.0 && c.g[i] >= -1e-3 * limits[i]) return static_cast<Constraint>(i + 1);
  }
  return Constraint::kNone;
}

Constraint ConstraintValues::Breached() const {
  for (std::size_t i = 0; i < kConstraints; ++i) {
    if (g[i] > 0.0) return static_cast<Constraint>(i + 1);
  }
  return Constraint::kNone;
}

double FollowerPhaseMargin(const Scenario& scenario) {
  const Model model = BuildModel(scenario);
  const LinearSystem system = LinearizeAtHover(model, 0.0, 0.0);
  FrequencyResponse loop;
  const LoopInfo& follower_z = LinearLoops()[static_cast<std::size_t>(FindLoop("follower_z"))];
  if (!FrequencyResponse::OpenLoop(system, follower_z, &loop).ok()) return NAN;
  // The crossings only, on a coarser grid than analyze's (each is refined to the round-off of ω
  // all the same): a crossing found is the same crossing, to the last digits.
  return Margins(loop, kMarginMinFrequency, kMarginMaxFrequency, 50, /*peaks=*/false).pm_deg;
}

ConstraintValues EvaluateConstraints(const PointResult& point, const Scenario& scenario) {
  ConstraintValues c;
  if (point.status != RunStatus::kOk) return c;
  const TuningParams& t = scenario.tuning;
  if (t.constraint_max_tilt > 0.0) {
    c.value[0] = point.metrics.tilt;
    c.g[0] = point.metrics.tilt - t.constraint_max_tilt;
  }
  if (t.constraint_max_rotor_rate > 0.0) {
    c.value[1] = point.metrics.peak_rotor_rate;
    c.g[1] = point.metrics.peak_rotor_rate - t.constraint_max_rotor_rate;
  }
  if (t.constraint_min_phase_margin > 0.0) {
    c.value[2] = FollowerPhaseMargin(scenario);
    c.g[2] = t.constraint_min_phase_margin - c.value[2];
  }
  return c;
}

bool UnstableAtHover(const Scenario& scenario) {
  const ModeSummary modes = LinearModes(scenario, kNeutralRate);
  return modes.trusted && !modes.stable;
}

}  // namespace tandemtune
