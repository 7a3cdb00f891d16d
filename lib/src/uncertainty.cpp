#include "tandemtune/uncertainty.hpp"

#include <algorithm>

#include "tandemtune/composition.hpp"
#include "tandemtune/random.hpp"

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

// docs/model.md §11: the sample's disturbances; the design keeps none.
void SetDisturbances(const Scenario& s, std::uint64_t sample, DisturbanceModel& d) {
  const DisturbanceParams& p = s.disturbance;
  const WindParams& w = p.wind;
  d.held = HasHeldNoise(s);
  d.wind = HasWind(s);
  d.active = d.held || d.wind || p.force_sensor.bias > 0.0 || p.imu.accel_bias > 0.0;
  for (std::uint64_t i = 0; i < 3; ++i) {
    d.force_bias[i] =
        p.force_sensor.bias > 0.0 ? p.force_sensor.bias * Spread(s, sample, kForceBias + i) : 0.0;
    d.accel_bias[i] =
        p.imu.accel_bias > 0.0 ? p.imu.accel_bias * Spread(s, sample, kAccelBias + i) : 0.0;
    d.wind_mean[i] = w.mean[i];
  }
  d.drag = w.drag;
  d.beam_drag = HasBeam(s.simulation.coupling) ? w.beam_drag : 0.0;
  d.seed = static_cast<std::uint64_t>(s.monte_carlo.seed);
  d.sample = sample;
  d.force_noise = p.force_sensor.noise;
  d.force_bandwidth = p.force_sensor.bandwidth;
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

}  // namespace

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
  Scenario design = s;
  design.payload.mass = s.payload.mass * p.mass_estimate;
  if (schedule != nullptr) schedule->gain->set(design, schedule->evaluate(design.payload.mass));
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
  return m;
}

}  // namespace tandemtune
