#include "tandemtune/core/scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/run_numerics.hpp"
#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/text.hpp"

namespace tandemtune {
namespace {

// True when ratio is a whole number n >= 1 within 1e-9 relative (docs/reliability.md's tolerance
// for ranges).
bool IsWholeMultiple(double ratio) {
  const double n = std::round(ratio);
  return n >= 1.0 && std::abs(ratio - n) <= 1e-9 * n;
}

// A step must be smaller than the horizon and divide `span` (the horizon or the output step) into
// whole steps; ok or the message naming the rule.
Status StepRule(const char* key, double step, double horizon, const char* span_key, double span) {
  if (!(step < horizon)) {
    return Status::Invalid(fmt::format("{}: must be smaller than simulation.horizon = {} (got {})",
                                       key, horizon, step));
  }
  if (!IsWholeMultiple(span / step)) {
    return Status::Invalid(fmt::format("{}: must divide {} = {} into whole steps (got {})", key,
                                       span_key, span, step));
  }
  return {};
}

// docs/model.md §3, "A logged manoeuvre": a log for a logged manoeuvre only, read and covering
// [log_start, log_start + T], on the fixed-step integrator.
Status ValidateManoeuvre(const Scenario& scenario) {
  const ManoeuvreParams& m = scenario.manoeuvre;
  const SimulationParams& sim = scenario.simulation;
  if (m.kind != ManoeuvreKind::kLogged) {
    if (!m.log.empty()) {
      return Status::Invalid(
          fmt::format("manoeuvre.log: names {}, but manoeuvre.kind is step; set manoeuvre.kind = "
                      "logged to fly it",
                      EchoPath(m.log)));
    }
    return {};
  }
  if (m.log.empty()) {
    return Status::Invalid(
        "manoeuvre.log: manoeuvre.kind = logged needs the CSV of the leader's reference (t_s, "
        "x_m, y_m, z_m)");
  }
  if (sim.integrator != IntegratorKind::kRk4 && sim.integrator != IntegratorKind::kAuto) {
    return Status::Invalid(fmt::format(
        "simulation.integrator: {} cannot integrate a logged manoeuvre, whose reference is held "
        "over each output sample; use rk4 or auto",
        ToString(sim.integrator)));
  }
  if (!m.log_data) return {};  // read by the front end; BuildModel refuses it unread
  const ManoeuvreLog& log = *m.log_data;
  const double end = m.log_start + sim.horizon;
  if (m.log_start < log.t.front() - 1e-9 || end > log.t.back() + 1e-9) {
    return Status::Invalid(fmt::format(
        "manoeuvre.log: {} covers {} to {} s, not manoeuvre.log_start = {} s to log_start + "
        "simulation.horizon = {} s",
        EchoPath(m.log), log.t.front(), log.t.back(), m.log_start, end));
  }
  return {};
}

}  // namespace

bool Contains(AxisSet set, int axis) {
  // Bit i is axis i: x = 1, y = 2, z = 4.
  static constexpr unsigned kMasks[] = {1, 2, 4, 3, 5, 6, 7};
  return (kMasks[static_cast<int>(set)] >> axis) & 1u;
}

bool HasHeldNoise(const Scenario& s) {
  const DisturbanceParams& d = s.disturbance;
  return d.force_sensor.noise > 0.0 || d.force_sensor.drift > 0.0 || d.imu.accel_noise > 0.0 ||
         d.leader_position_noise > 0.0 || d.wind.turbulence > 0.0;
}

bool HasHeldInputs(const Scenario& s) {
  return HasHeldNoise(s) || s.manoeuvre.kind == ManoeuvreKind::kLogged;
}

void ManoeuvreLog::At(double at, double r[3], double v[3]) const {
  // docs/model.md §3, "A logged manoeuvre": the sample interval [t_j, t_j+1] holding `at`.
  const auto it = std::upper_bound(t.begin(), t.end(), at);
  const std::size_t j = std::min<std::size_t>(
      it == t.begin() ? 0 : static_cast<std::size_t>(it - t.begin()) - 1, t.size() - 2);
  const double h = t[j + 1] - t[j], u = (at - t[j]) / h;
  for (std::size_t i = 0; i < 3; ++i) {
    const double p0 = pos[i][j], p1 = pos[i][j + 1];
    if (vel[i].empty()) {  // linear: r = p0 + u (p1 − p0), ṙ = (p1 − p0)/h
      r[i] = p0 + u * (p1 - p0);
      v[i] = (p1 - p0) / h;
      continue;
    }
    // Cubic Hermite of (p0, v0) and (p1, v1) on [0, 1] in u.
    const double m0 = h * vel[i][j], m1 = h * vel[i][j + 1];
    const double u2 = u * u, u3 = u2 * u;
    r[i] = (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * p1 +
           (u3 - u2) * m1;
    v[i] = ((6 * u2 - 6 * u) * p0 + (3 * u2 - 4 * u + 1) * m0 + (-6 * u2 + 6 * u) * p1 +
            (3 * u2 - 2 * u) * m1) /
           h;
  }
}

bool HasWind(const Scenario& s) {
  const WindParams& w = s.disturbance.wind;
  return w.turbulence > 0.0 || w.mean[0] != 0.0 || w.mean[1] != 0.0 || w.mean[2] != 0.0;
}

RotorBoundsInfo RotorBounds(const Scenario& s) {
  RotorBoundsInfo b;
  b.on = s.vehicle.rotor_max > 0.0 || HasBeam(s.simulation.coupling);
  b.min = s.vehicle.rotor_min;
  b.max = s.vehicle.rotor_max > 0.0 ? s.vehicle.rotor_max : kPhysicalRotorMax;
  return b;
}

Status Validate(const Scenario& scenario) {
  for (const ParameterInfo& p : ScenarioParameters()) {
    if (Status problem = CheckValue(p, p.get(scenario)); !problem.ok()) {
      return problem.WithContext(p.key);
    }
  }
  // docs/model.md §5: Δt_out divides T; a fixed integrator step divides Δt_out; no step reaches the
  // horizon.
  const SimulationParams& sim = scenario.simulation;
  if (Status p = StepRule("simulation.output_step", sim.output_step, sim.horizon,
                          "simulation.horizon", sim.horizon);
      !p.ok()) {
    return p;
  }
  if (sim.horizon / sim.output_step > 1e8) {
    return Status::Invalid(fmt::format(
        "simulation.output_step: gives more than 1e8 output samples (got {})", sim.output_step));
  }
  if (Status p = ValidateManoeuvre(scenario); !p.ok()) return p;
  const bool physical = HasBeam(sim.coupling), stiff = IsStiff(sim.coupling);
  const SimulationParams resolved = ResolveIntegrator(scenario);
  if (resolved.integrator == IntegratorKind::kRk4) {
    Status p = StepRule(stiff ? "simulation.stiff_rk4_step" : "simulation.rk4_step",
                        resolved.rk4_step, sim.horizon, "simulation.output_step", sim.output_step);
    if (!p.ok()) return p;
  }
  if (resolved.integrator == IntegratorKind::kRk4Dense ||
      resolved.integrator == IntegratorKind::kDp5) {
    Status p = StepRule("simulation.dense_step", sim.dense_step, sim.horizon, "simulation.horizon",
                        sim.horizon);
    if (!p.ok()) return p;
  }
  // docs/model.md §13: a pre-flight step the coupling cannot do.
  if (scenario.preflight.hover > 0.0 && scenario.preflight.mass_from_force == Switch::kOn &&
      !physical) {
    return Status::Invalid(
        "preflight.mass_from_force: needs a grip that carries the beam (simulation.coupling = "
        "physical); set it off or preflight.hover = 0");
  }
  if (scenario.preflight.gain_scaling == Switch::kOn &&
      (scenario.preflight.hover_thrust == Switch::kOff || scenario.preflight.hover == 0.0)) {
    return Status::Invalid(
        "preflight.gain_scaling: scales by the hover speed the routine learns; needs "
        "preflight.hover > 0 and preflight.hover_thrust on");
  }
  // docs/model.md §9: the physical coupling's own rules.
  if (physical && !(scenario.payload.mass >= kMinPhysicalPayload)) {
    return Status::Invalid(fmt::format(
        "payload.mass: must be >= {} kg for simulation.coupling = physical, where the beam is a "
        "body of its own (got {})",
        kMinPhysicalPayload, scenario.payload.mass));
  }
  // A grip so soft that the beam's weight alone stretches it beyond the divergence limit: the run
  // would end at its first state.
  if (const double stretch =
          scenario.payload.mass * scenario.gravity / (2.0 * scenario.grip.stiffness);
      physical && !(stretch < sim.divergence_stretch)) {
    return Status::Invalid(fmt::format(
        "grip.stiffness: the beam's weight alone stretches each grip by {:.4g} m at payload.mass = "
        "{} kg, beyond simulation.divergence_stretch = {} m (got {} N/m)",
        stretch, scenario.payload.mass, sim.divergence_stretch, scenario.grip.stiffness));
  }
  if (physical && !(2.0 * scenario.payload.radius < scenario.payload.beam_length)) {
    return Status::Invalid(
        fmt::format("payload.radius: must be below half of payload.beam_length = {} (got {})",
                    scenario.payload.beam_length, scenario.payload.radius));
  }
  // docs/model.md §10: rotor bounds must let both vehicles hover.
  const VehicleParams& veh = scenario.vehicle;
  if (const RotorBoundsInfo bounds = RotorBounds(scenario); bounds.on) {
    const char* whose = veh.rotor_max > 0.0 ? "" : " (the physical coupling's default)";
    if (!(bounds.min < bounds.max)) {
      return Status::Invalid(
          fmt::format("vehicle.rotor_min: must be below vehicle.rotor_max = {}{} (got {})",
                      bounds.max, whose, veh.rotor_min));
    }
    const double hover = std::sqrt((veh.mass + 0.5 * scenario.payload.mass) * scenario.gravity /
                                   (4.0 * veh.thrust_constant));
    if (!(bounds.min < hover && hover < bounds.max)) {
      return Status::Invalid(fmt::format(
          "vehicle.rotor_max: the hover speed {:.1f} rpm at payload.mass = {} kg must lie inside "
          "[vehicle.rotor_min, vehicle.rotor_max] = [{}, {}]{}",
          hover, scenario.payload.mass, bounds.min, bounds.max, whose));
    }
  }
  const TuningParams& t = scenario.tuning;
  if (t.metric_weight == 0.0 && t.effort_weight == 0.0 && t.tilt_weight == 0.0) {
    return Status::Invalid(
        "tuning.metric_weight: the objective's weights (tuning.metric_weight, "
        "tuning.effort_weight, tuning.tilt_weight) are all 0, so every gain would tie");
  }
  if (t.constraint_max_tilt > 0.0 && !HasBeam(sim.coupling)) {
    return Status::Invalid(
        "tuning.constraint.max_tilt: the paper coupling has no beam of its own to tilt; set "
        "simulation.coupling = physical");
  }
  // docs/model.md §11: held noise needs a fixed step on the samples; a wind needs a drag to act.
  if (HasHeldNoise(scenario) && sim.integrator != IntegratorKind::kRk4 &&
      sim.integrator != IntegratorKind::kAuto) {
    return Status::Invalid(fmt::format(
        "simulation.integrator: {} cannot integrate noise held over each output sample (the "
        "disturbance block's noise or turbulence); use rk4 or auto",
        ToString(sim.integrator)));
  }
  const WindParams& wind = scenario.disturbance.wind;
  if (HasWind(scenario) && !(wind.drag > 0.0) && !(physical && wind.beam_drag > 0.0)) {
    return Status::Invalid(
        "disturbance.wind.drag: a wind acts only through a drag coefficient; set it > 0 "
        "(got 0)");
  }
  if (sim.cvode_linear_solver == LinearSolverKind::kSparse &&
      sim.cvode_jacobian != JacobianKind::kAutodiff) {
    return Status::Invalid(
        "simulation.cvode_linear_solver: sparse needs simulation.cvode_jacobian = autodiff "
        "(CVODE's difference quotients fill a dense matrix)");
  }
  if (Status p = CompositionProblem(sim.coupling, scenario.follower.law); !p.ok()) {
    return p;
  }
  const AttitudeParams& att = scenario.attitude;
  if (att.gain_mode == AttitudeGainMode::kExplicit) {
    const AttitudeGains& k = att.explicit_gains;
    const double proportional[] = {k.kp_roll, k.kp_pitch, k.kp_yaw};
    const char* names[] = {"kp_roll", "kp_pitch", "kp_yaw"};
    for (int i = 0; i < 3; ++i) {
      if (!(proportional[i] > 0.0)) {
        return Status::Invalid(
            fmt::format("attitude.explicit.{}: must be > 0 when attitude.gains = explicit (got {})",
                        names[i], proportional[i]));
      }
    }
  }
  return {};
}

}  // namespace tandemtune
