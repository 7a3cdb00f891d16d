#include "tandemtune/optimize/tuning_limits.hpp"

#include <cmath>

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

bool UnstableAtHover(const Scenario& scenario) {
  const ModeSummary modes = LinearModes(scenario, kNeutralRate);
  return modes.trusted && !modes.stable;
}

}  // namespace tandemtune
