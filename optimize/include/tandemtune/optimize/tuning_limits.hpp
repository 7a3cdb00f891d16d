// The acceptance limits as constraints of tuning (docs/optimize.md, "The acceptance limits as
// constraints"): a gain is an optimum only where it also meets the limits the verdict judges it by
// (docs/model.md §12), so that no table, joint table or refinement hands over a gain the
// validation would fail for a reason other than its error.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/optimize/sweep.hpp"

namespace tandemtune {

/// The first acceptance limit a point's result shows it breaks, in the order they are checked
/// (stability at hover, which the result does not show, is UnstableAtHover).
enum class Breach {
  kNone,
  kSamples,  ///< a Monte Carlo sample whose run does not end ok
  kGrowth,   ///< the nominal run's envelope grows beyond acceptance.max_growth
};

/// Whether the envelope of a run's error grows beyond acceptance.max_growth where that is judged:
/// the last quarter's peak above 1 % of acceptance.max_error, so that round-off around a settled
/// error is not growth (docs/model.md §12).
bool EnvelopeGrows(const Metrics& metrics, const AcceptanceParams& limits);

/// The limit an evaluated point breaks among those its result shows (samples, growth); kNone for a
/// point that meets them and for a point with no result (its run not ok or its objective not
/// finite: it is no candidate anyway). acceptance.max_error is not a constraint of tuning: the
/// error is what tuning minimises, so a limit on it would only relabel the best gain there is; the
/// validation judges it.
Breach ResultBreach(const PointResult& point, const Scenario& scenario);

/// The constraints of tuning.constraint.* (docs/optimize.md, "Constraints"), in the order they are
/// checked.
enum class Constraint {
  kNone,
  kMaxTilt,         ///< the physical beam's peak tilt [rad]
  kMaxRotorRate,    ///< the follower's peak rotor-speed rate [rpm/s]
  kMinPhaseMargin,  ///< the follower's vertical loop's phase margin at hover [deg]
};
inline constexpr std::size_t kConstraints = 3;
/// "max_tilt", "max_rotor_rate", "min_phase_margin"; "none".
const char* ToString(Constraint constraint);
/// Whether any tuning.constraint.* is set.
bool HasConstraints(const TuningParams& tuning);
/// The limits of tuning.constraint.*, in the order of Constraint after kNone (0: not set).
std::array<double, kConstraints> ConstraintLimits(const TuningParams& tuning);

/// Each set constraint as g ≤ 0 in its own unit at a point whose nominal run is ok: the peak tilt
/// minus its limit [rad], the peak rotor rate minus its limit [rpm/s], the limit minus the phase
/// margin [deg] (−inf where the loop has no gain crossover); NaN for one not set. Also the
/// quantities themselves, for the table's columns.
struct ConstraintValues {
  double g[kConstraints] = {NAN, NAN, NAN};
  double value[kConstraints] = {NAN, NAN, NAN};
  /// The first constraint with g > 0, or kNone.
  Constraint Breached() const;
};
/// The set constraint whose g is within 0.1 % of its limit (or beyond it), the first of them, or
/// kNone: the one that holds an optimum on its boundary.
Constraint ActiveConstraint(const TuningParams& tuning, const ConstraintValues& values);

/// A set constraint as an inequality g(x) ≤ 0 for NLopt (the signature of its C++ vfunc), over an
/// objective that keeps the values of the point it evaluated last (`last_x`, `last`): NLopt asks
/// at that point, and any other x is evaluated first. 0 where the run was not ok (the objective
/// is +inf there), and bounded below, so that a loop without a gain crossover is far inside but
/// finite.
template <class Objective>
struct InequalityConstraint {
  Objective* objective;
  std::size_t index;
  static double Call(const std::vector<double>& x, std::vector<double>& /*grad*/, void* self) {
    const InequalityConstraint& c = *static_cast<InequalityConstraint*>(self);
    if (x != c.objective->last_x) (*c.objective)(x);
    const double g = c.objective->last.g[c.index];
    return std::isnan(g) ? 0.0 : std::max(g, -1e6);
  }
};

/// The constraints at `point` of `scenario` (the phase margin from its linearisation at hover,
/// computed only when that constraint is set). A point whose run is not ok breaks none: it is no
/// candidate anyway.
ConstraintValues EvaluateConstraints(const PointResult& point, const Scenario& scenario);

/// The phase margin of the follower's vertical loop (linear_ports.hpp's follower_z) of `scenario`
/// at hover [deg]; +inf without a gain crossover.
double FollowerPhaseMargin(const Scenario& scenario);

/// Whether `scenario`'s closed loop is unstable at hover: its linearisation can be judged and has a
/// growing mode (spectrum.hpp's LinearModes at kNeutralRate). A linearisation that cannot be judged
/// is not a breach.
bool UnstableAtHover(const Scenario& scenario);

}  // namespace tandemtune
