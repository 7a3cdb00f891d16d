// Monte Carlo samples of model error (docs/robust.md): what one sample's truth is, drawn from the
// scenario's spreads by the counter-based generator (random.hpp), and the model of that truth
// under controllers designed for the nominal scenario.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "tandemtune/core/model.hpp"
#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/scenario_schema.hpp"

namespace tandemtune {

/// One sample's truth as relative factors on the scenario's values (1 = as designed).
struct PlantSample {
  struct Vehicle {
    double thrust_constant = 1.0, drag_constant = 1.0, mass = 1.0, inertia = 1.0,
           rotor_time_constant = 1.0;
  };
  Vehicle leader, follower;
  double grip_stiffness = 1.0, grip_damping = 1.0;
  double mass_estimate = 1.0;  ///< m̂_P / m_P
  std::uint64_t index = 0;     ///< the sample's number: the key of its biases and held noise
};

/// Gains taken from schedules of the payload mass (a fitted model's Evaluate per gain): one for a
/// schedule of P_Z, several for a schedule of several gains.
struct GainSchedule {
  struct Gain {
    const ParameterInfo* param = nullptr;
    std::function<double(double)> evaluate;  ///< mass [kg] → gain [the gain's unit]
  };
  std::vector<Gain> gains;
  /// Sets every gain in `scenario` to its schedule's value at `mass` [kg].
  void Apply(double mass, Scenario& scenario) const;
};

/// Whether the follower's controllers are designed for a mass it is told or reads rather than the
/// true one (disturbance.mass_estimate, or the pre-flight routine's mass from force): a scheduled
/// controller then takes its gains at that mass, per sample.
bool FliesEstimatedMass(const Scenario& scenario);

/// Whether the scenario asks for Monte Carlo: more than one sample, or any spread.
bool IsMonteCarlo(const Scenario& scenario);

/// What the pre-flight routine leaves in sample `sample` (docs/model.md §13, M60–M62a): the
/// sensors' offsets in the climb and the payload mass it reads. Without noise the tare leaves no
/// offset and the mass is exact. Meaningful where scenario.preflight.hover > 0.
struct PreflightResult {
  double force_offset[3] = {};  ///< the force sensor's offset in the climb [N]
  double accel_offset[3] = {};  ///< the accelerometer's [m/s²]
  double mass = 0.0;            ///< m̂_P read from the static grip force [kg]
};
PreflightResult RunPreflight(const Scenario& scenario, std::uint64_t sample);

/// Sample `sample`'s truth: factor 1 + spread·u per parameter (per vehicle where it has one), u
/// from stream (parameter, vehicle) of key (monte_carlo.seed, sample), uniform in [−1, 1] or a
/// standard normal clipped to ±4 (uncertainty.distribution). A zero spread gives exactly 1.
PlantSample DrawSample(const Scenario& scenario, std::uint64_t sample);

/// The closed loop of that truth: the controllers (attitude gains, hover speed, the collective's
/// kF, the follower's mass m, the sensor's weight share) designed for the scenario with payload
/// mass m̂_P; the bodies (kF, kM, mQ, inertia, τ_m, the grips, the beam at its true m_P) the
/// sample's; the disturbances of docs/model.md §11 drawn for sample `sample.index`. With every
/// factor 1 and no disturbance it is BuildModel(scenario), bit for bit.
/// With `schedule`, the design's gains are the schedule's values at the payload mass the
/// controllers are told or read, m̂_P, as a scheduled controller would fly them (docs/robust.md).
Model BuildSampleModel(const Scenario& scenario, const PlantSample& sample,
                       const GainSchedule* schedule = nullptr);

}  // namespace tandemtune
