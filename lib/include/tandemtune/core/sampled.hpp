// Software in the loop (docs/controller.md): the closed loop flown by a follower controller that
// runs outside the model at its own sample rate, as flight code does. The plant, the leader and
// the follower's sensors are the model's, integrated continuously; at each sample instant the
// controller is handed what the follower measures and its commands are held until the next (a
// zero-order hold). The metrics, the divergence rules and the result are Simulate's.
//
//   class MyController final : public SampledController { … };
//   MyController controller;
//   SampledRunOptions options;
//   options.rate_hz = 250.0;
//   options.payload = scenario.payload.mass;
//   RunResult run = SimulateSampled(BuildModel(scenario), scenario.simulation, controller,
//   options);
#pragma once

#include <string>

#include "tandemtune/core/model.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/core/status.hpp"
#include "tandemtune/core/stop.hpp"

namespace tandemtune {

/// What the follower has at one sample, in the world frame (x forward, y left, z up): the same
/// quantities the continuous law reads (docs/model.md §4, §9).
struct ControllerReadings {
  double force[3];           ///< the grip force its sensor reads, tared [N]
  double accel[3];           ///< its acceleration as its IMU filters it, â_F [m/s²]
  double vel[3];             ///< its velocity [m/s]
  double pos[3];             ///< its position [m]
  double payload;            ///< the payload mass it is told or read [kg]
  double direction[3];       ///< the beam's direction d at its grip (e1 on the paper coupling) [-]
  double direction_rate[3];  ///< ḋ [1/s]
  double far_accel[3];       ///< the IMU filter of the far end's acceleration, â_far [m/s²]
};

/// What its inner loop takes: φ^d, θ^d [rad] (ψ^d = 0) and Δω_F, the collective rotor-speed
/// increment over its hover speed [rpm].
struct ControllerCommands {
  double roll = 0.0, pitch = 0.0, collective = 0.0;
};

/// A controller flown at its own rate. Reset() before each run; Step() once a sample, in time
/// order. Neither is called from more than one thread at a time.
class SampledController {
 public:
  virtual ~SampledController() = default;
  virtual void Reset() = 0;
  virtual ControllerCommands Step(const ControllerReadings& readings) = 0;
};

struct SampledRunOptions {
  double rate_hz = 250.0;  ///< the controller's sample rate f_s [Hz]
  double payload = 0.0;    ///< the payload mass the controller is told [kg]
  /// The longest RK4 step of the plant between two instants (samples of the controller or of the
  /// output) [s]: each interval is cut into equal steps no longer than this.
  double max_step = 1e-3;
  /// The follower's IMU filters start at their input's constant part, the accelerometer's bias
  /// (as after a hover, where the true acceleration is zero), instead of at zero.
  bool settled_sensors = false;
};

/// Ok where `model` can be flown by a sampled controller, else invalid with why not (a composition
/// registered outside the library), and options out of range (the field rate_hz > 0 and finite,
/// max_step > 0).
Status SampledRunProblem(const Model& model, const SampledRunOptions& options);

/// The run of `model` with the follower law replaced by `controller`, sampled at
/// options.rate_hz from t = 0 with its commands held (zero-order hold). The plant is integrated by
/// classical RK4 between the instants of the controller's samples and of the output samples
/// k·Δt_out, never longer than options.max_step; held noise changes at the output samples, as in
/// Simulate. Output samples, metrics, divergence and statuses as Simulate's; the observer sees
/// the state of the sampled loop (the law's block holds the held commands). Call only where
/// SampledRunProblem is ok.
RunResult SimulateSampled(const Model& model, const SimulationParams& numerics,
                          SampledController& controller, const SampledRunOptions& options,
                          SampleObserver* observer = nullptr, StopToken stop = {});

}  // namespace tandemtune
