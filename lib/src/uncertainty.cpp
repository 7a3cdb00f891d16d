#include "tandemtune/core/uncertainty.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/internal/random.hpp"

namespace tandemtune {
namespace {

using namespace streams;  // NOLINT: the generator's streams, random.hpp

// u of (M49), docs/model.md §10: uniform in [−1, 1] or a standard normal clipped to ±4.
double Spread(const Scenario& s, std::uint64_t sample, std::uint64_t stream) {
  const RandomStream random(static_cast<std::uint64_t>(s.monte_carlo.seed), sample, stream);
  return s.uncertainty.distribution == SpreadDistribution::kUniform
             ? 2.0 * random.Uniform(0) - 1.0
             : std::clamp(random.Normal(0), -4.0, 4.0);
}

// 1 + s·u of (M49).
double Factor(const Scenario& s, std::uint64_t sample, std::uint64_t stream, double spread) {
  if (spread == 0.0) return 1.0;
  return 1.0 + spread * Spread(s, sample, stream);
}

// Axis i's constant force-sensor bias of the sample [N] (M53).
double ForceBias(const Scenario& s, std::uint64_t sample, std::uint64_t i) {
  const double spread = s.disturbance.force_sensor.bias;
  return spread > 0.0 ? spread * Spread(s, sample, kForceBias + i) : 0.0;
}

// Axis i's constant accelerometer bias of the sample [m/s²] (M53).
double AccelBias(const Scenario& s, std::uint64_t sample, std::uint64_t i) {
  const double spread = s.disturbance.imu.accel_bias;
  return spread > 0.0 ? spread * Spread(s, sample, kAccelBias + i) : 0.0;
}

// σ of a held noise's average over a window of T seconds (docs/model.md §13), exactly as the
// run's generator makes it (disturbance.cpp): N = T / Δt_out held values of a first-order
// (AR(1)) sequence of σ and correlation ρ = e^{−2π f_c Δt_out} between holds (ρ = 0: white).
// Var = σ²/N [(1 + ρ)/(1 − ρ) − 2ρ (1 − ρ^N) / (N (1 − ρ)²)].
double AverageSigma(double sigma, double bandwidth, double window, double hold) {
  if (sigma == 0.0) return 0.0;
  const double n = std::max(1.0, std::round(window / hold));
  const double rho = bandwidth > 0.0 ? std::exp(-2.0 * std::numbers::pi * bandwidth * hold) : 0.0;
  const double ratio = (1.0 + rho) / (1.0 - rho) -
                       2.0 * rho * (1.0 - std::pow(rho, n)) / (n * (1.0 - rho) * (1.0 - rho));
  return sigma * std::sqrt(ratio / n);
}

// The force sensor's offset drift on axis i (docs/model.md §11, M53b): a random walk B of
// intensity q from the last tare. The pre-flight routine tares on the ground before its hover of
// T_h seconds, so at the climb's start B has run for T_h (without the routine it starts at t = 0).
// B(T_h) and the hover's average M = (1/T_h)∫B dt are jointly Gaussian, Var B = q²T_h,
// Var M = q²T_h/3, Cov = q²T_h/2; drawn exactly as B = q√T_h z₁, M = B/2 + q√(T_h/12) z₂.
struct DriftDraw {
  double start = 0.0, hover_mean = 0.0;  // [N]
};
DriftDraw DrawDrift(const Scenario& s, std::uint64_t sample, std::uint64_t i) {
  const double q = s.disturbance.force_sensor.drift, t = s.preflight.hover;
  if (q == 0.0 || t == 0.0) return {};
  double z[4];
  RandomStream(static_cast<std::uint64_t>(s.monte_carlo.seed), sample, kDriftStart + i)
      .Normals(0, z);
  DriftDraw d;
  d.start = q * std::sqrt(t) * z[0];
  d.hover_mean = 0.5 * d.start + q * std::sqrt(t / 12.0) * z[1];
  return d;
}

}  // namespace

PreflightResult RunPreflight(const Scenario& s, std::uint64_t sample) {
  const PreflightParams& r = s.preflight;
  const ForceSensorNoise& f = s.disturbance.force_sensor;
  const double hold = s.simulation.output_step;
  const double force_sigma = AverageSigma(f.noise, f.bandwidth, r.hover, hold);
  const double accel_sigma = AverageSigma(s.disturbance.imu.accel_noise, 0.0, r.hover, hold);
  const auto draw = [&](std::uint64_t stream, double sigma) {
    if (sigma == 0.0) return 0.0;
    const RandomStream random(static_cast<std::uint64_t>(s.monte_carlo.seed), sample, stream);
    return sigma * random.Normal(0);
  };
  PreflightResult out;
  for (std::uint64_t i = 0; i < 3; ++i) {
    // A tare takes the average reading for the offset: the bias goes, the average noise stays.
    out.force_offset[i] =
        r.tare == Switch::kOn ? -draw(kTareForce + i, force_sigma) : ForceBias(s, sample, i);
    out.accel_offset[i] =
        r.tare == Switch::kOn ? -draw(kHoverAccel + i, accel_sigma) : AccelBias(s, sample, i);
  }
  // A level beam on pins loads each grip with m_P g/2, read as −m_P g/2 + offset + noise + the
  // drift's average over the hover.
  const double static_reading = -0.5 * s.payload.mass * s.gravity + out.force_offset[2] +
                                draw(kHoverForce + 2, force_sigma) +
                                DrawDrift(s, sample, 2).hover_mean;
  out.mass = std::max(0.0, -2.0 * static_reading / s.gravity);
  return out;
}

namespace {

// docs/model.md §11: the sample's disturbances; the design keeps none.
void SetDisturbances(const Scenario& s, std::uint64_t sample, DisturbanceModel& d) {
  const DisturbanceParams& p = s.disturbance;
  const WindParams& w = p.wind;
  d.held = HasHeldNoise(s);
  d.wind = HasWind(s);
  d.active = d.held || d.wind || p.force_sensor.bias > 0.0 || p.imu.accel_bias > 0.0;
  for (std::uint64_t i = 0; i < 3; ++i) {
    d.force_bias[i] = ForceBias(s, sample, i);
    d.accel_bias[i] = AccelBias(s, sample, i);
    d.wind_mean[i] = w.mean[i];
  }
  d.drag = w.drag;
  d.beam_drag = HasBeam(s.simulation.coupling) ? w.beam_drag : 0.0;
  d.seed = static_cast<std::uint64_t>(s.monte_carlo.seed);
  d.sample = sample;
  d.force_noise = p.force_sensor.noise;
  d.force_bandwidth = p.force_sensor.bandwidth;
  d.force_drift = p.force_sensor.drift;
  for (std::uint64_t i = 0; i < 3; ++i) d.force_drift_start[i] = DrawDrift(s, sample, i).start;
  d.accel_noise = p.imu.accel_noise;
  d.leader_noise = p.leader_position_noise;
  d.turbulence = w.turbulence;
  // Taylor's frozen turbulence, carried past at the mean wind's speed, at least 1 m/s (M55).
  const double speed = std::max(
      1.0, std::sqrt(w.mean[0] * w.mean[0] + w.mean[1] * w.mean[1] + w.mean[2] * w.mean[2]));
  d.gust_tau_horizontal = w.scale_length / speed;
  d.gust_tau_vertical = w.scale_length_vertical / speed;
}

PlantSample::Vehicle DrawVehicle(const Scenario& s, std::uint64_t sample, std::uint64_t offset) {
  const UncertaintyParams& u = s.uncertainty;
  PlantSample::Vehicle v;
  v.thrust_constant = Factor(s, sample, offset + kThrust, u.thrust_constant);
  v.drag_constant = Factor(s, sample, offset + kDrag, u.drag_constant);
  v.mass = Factor(s, sample, offset + kMass, u.vehicle_mass);
  v.inertia = Factor(s, sample, offset + kInertia, u.inertia);
  v.rotor_time_constant = Factor(s, sample, offset + kRotorLag, u.rotor_time_constant);
  return v;
}

// The vehicle's body as the sample has it; its controller (gains, ω_h, design kF, trim mass)
// untouched.
void ApplyBody(const Scenario& s, const PlantSample::Vehicle& f, VehicleModel& v) {
  VehicleParams body = s.vehicle;
  body.thrust_constant *= f.thrust_constant;
  body.drag_constant *= f.drag_constant;
  body.mass *= f.mass;
  for (double& axis : body.inertia) axis *= f.inertia;
  body.rotor_time_constant *= f.rotor_time_constant;
  SetVehicleBody(s, body, v);
}

// docs/model.md §13: the offsets the routine leaves, and the hover speed it learnt: the truth's
// trim ω = √(m g / (4 kF)) of the mass the follower holds up with its own rotors' kF.
void ApplyPreflight(const Scenario& s, const PreflightResult& routine, Model& m) {
  DisturbanceModel& d = m.disturbance;
  for (int i = 0; i < 3; ++i) {
    d.force_bias[i] = routine.force_offset[i];
    d.accel_bias[i] = routine.accel_offset[i];
    d.active = d.active || d.force_bias[i] != 0.0 || d.accel_bias[i] != 0.0;
  }
  if (s.preflight.hover_thrust == Switch::kOn) {
    const double held =
        m.follower.mass + (HasBeam(s.simulation.coupling) ? 0.5 * s.payload.mass : 0.0);
    const double design = m.follower.hover_speed;
    m.follower.hover_speed = std::sqrt(held * s.gravity / (4.0 * m.follower.thrust_constant));
    // (M61a): the loop gain 8 kF ω_h P_Z / m_held = 2 g P_Z / ω_h kept at the design's.
    if (s.preflight.gain_scaling == Switch::kOn) {
      const double ratio = m.follower.hover_speed / design;
      m.admittance.p_z *= ratio;
      m.admittance.d_z *= ratio;
    }
  }
}

}  // namespace

void GainSchedule::Apply(double mass, Scenario& scenario) const {
  for (const Gain& g : gains) g.param->set(scenario, g.evaluate(mass));
}

bool FliesEstimatedMass(const Scenario& s) {
  return s.disturbance.mass_estimate > 0.0 ||
         (s.preflight.hover > 0.0 && s.preflight.mass_from_force == Switch::kOn);
}

bool IsMonteCarlo(const Scenario& s) {
  const UncertaintyParams& u = s.uncertainty;
  return s.monte_carlo.samples > 1 || u.thrust_constant > 0.0 || u.drag_constant > 0.0 ||
         u.vehicle_mass > 0.0 || u.inertia > 0.0 || u.rotor_time_constant > 0.0 ||
         u.grip_stiffness > 0.0 || u.grip_damping > 0.0 || s.disturbance.mass_estimate > 0.0 ||
         HasHeldNoise(s) || HasWind(s) || s.disturbance.force_sensor.bias > 0.0 ||
         s.disturbance.imu.accel_bias > 0.0;
}

PlantSample DrawSample(const Scenario& s, std::uint64_t sample) {
  PlantSample p;
  p.index = sample;
  p.leader = DrawVehicle(s, sample, 0);
  p.follower = DrawVehicle(s, sample, kFollowerOffset);
  p.grip_stiffness = Factor(s, sample, kGripStiffness, s.uncertainty.grip_stiffness);
  p.grip_damping = Factor(s, sample, kGripDamping, s.uncertainty.grip_damping);
  p.mass_estimate = Factor(s, sample, kMassEstimate, s.disturbance.mass_estimate);
  return p;
}

// docs/model.md §10 (M49): the controllers of the design at m̂_P, the bodies of the truth.
Model BuildSampleModel(const Scenario& s, const PlantSample& p, const GainSchedule* schedule) {
  const bool preflight = s.preflight.hover > 0.0;
  const PreflightResult routine = preflight ? RunPreflight(s, p.index) : PreflightResult{};
  Scenario design = s;
  design.payload.mass = s.payload.mass * p.mass_estimate;
  if (preflight && s.preflight.mass_from_force == Switch::kOn) design.payload.mass = routine.mass;
  if (schedule != nullptr) schedule->Apply(design.payload.mass, design);
  Model m = BuildModel(design);
  Scenario truth = s;
  truth.grip.stiffness *= p.grip_stiffness;
  truth.grip.rot_stiffness *= p.grip_stiffness;
  truth.grip.damping *= p.grip_damping;
  truth.grip.twist_damping *= p.grip_damping;
  truth.grip.rot_damping *= p.grip_damping;
  const double estimated = m.beam.estimated_mass;
  m.beam = BuildBeam(truth);  // the beam at its true mass, the grips the sample's
  m.beam.estimated_mass = estimated;
  ApplyBody(s, p.leader, m.leader);
  ApplyBody(s, p.follower, m.follower);
  SetDisturbances(s, p.index, m.disturbance);
  if (preflight) ApplyPreflight(s, routine, m);
  return m;
}

}  // namespace tandemtune
