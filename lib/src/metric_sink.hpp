// The sink every scalar run delivers its samples to (simulator.cpp's integrators, sampled.cpp's
// sampled controller): divergence, the observer, the Err_z metrics and the held noise's advance;
// and the run's result from what the sink saw. Internal to the core.
#pragma once

#include <algorithm>
#include <cmath>
#include <span>

#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/disturbance.hpp"
#include "tandemtune/core/internal/integrators.hpp"
#include "tandemtune/core/internal/run_steps.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/core/spectrum.hpp"

namespace tandemtune::detail {

// Checks divergence (docs/model.md §5), forwards the sample to the observer and accumulates the
// Err_z metrics (ErrorAccumulator, run_steps.hpp, which the batch kernel's lanes share).
class MetricSink final : public SampleSink {
 public:
  MetricSink(const Model& model, const SimulationParams& numerics, SampleObserver* observer,
             StopToken stop)
      : model_(model),
        output_step_(numerics.output_step),
        outputs_(static_cast<std::size_t>(std::llround(numerics.horizon / numerics.output_step))),
        observer_(observer),
        stop_(stop),
        components_{model.layout->leader_height(),
                    model.layout->follower_height(),
                    model.layout->follower() + vehicle_state::kRotor,
                    model.layout->follower() + vehicle_state::kRotor + 1,
                    model.layout->follower() + vehicle_state::kRotor + 2,
                    model.layout->follower() + vehicle_state::kRotor + 3} {
    if (model.disturbance.held) noise_.Reset(model.disturbance);
    if (model.logged) Hold(0);
  }

  const DisturbanceInputs* Inputs() const override {
    if (model_.logged) return &held_;
    return model_.disturbance.held ? &noise_.inputs() : nullptr;
  }

  std::span<const std::size_t> SampleComponents() const override {
    // The metric reads z_L and z_F (and the follower's rotors for the effort); an observer wants
    // everything.
    if (observer_ != nullptr || model_.track_tilt) return {};  // the tilt reads whole states
    return std::span(components_, model_.track_effort ? 6 : 2);
  }

  bool StopRequested() const override { return stop_.stop_requested(); }

  void OnSaturation() override { saturated_ = true; }
  bool saturated() const { return saturated_; }

  bool CheckState(std::span<const double> x) override {
    if (stop_.stop_requested()) {
      stopped_ = true;
      return false;
    }
    if (const Departure why = StateDeparture(model_, x)) {  // docs/model.md §5, §9, §12
      departure_ = why;
      return false;
    }
    return true;
  }

  bool OnSample(std::size_t k, double t, std::span<const double> x) override {
    if (stop_.stop_requested()) {
      stopped_ = true;
      return false;
    }
    if (observer_ != nullptr) observer_->OnSample(k, t, x);
    ++samples_;
    end_time_ = t;
    const std::size_t wanted = model_.track_effort ? 6 : 2;
    double z[6];
    for (std::size_t c = 0; c < wanted; ++c) z[c] = x[components_[c]];
    errors_.Add(k, outputs_, z, output_step_, model_.track_effort);
    if (model_.track_tilt) tilt_ = std::max(tilt_, std::abs(BeamTilt(model_, x)));
    if (model_.disturbance.held) noise_.Advance(k);  // the values held over [t_k, t_{k+1})
    if (model_.logged) Hold(k);
    return true;
  }

  // A logged manoeuvre's inputs over [t_k, t_{k+1}): the noise's, and the reference's slope
  // there (docs/model.md §3).
  void Hold(std::size_t k) {
    if (model_.disturbance.held) held_ = noise_.inputs();
    const double* r = model_.logged_reference.data();
    const std::size_t n = model_.logged_reference.size();
    for (std::size_t i = 0; i < 3; ++i) {
      held_.reference_velocity[i] =
          3 * (k + 1) + i < n ? (r[3 * (k + 1) + i] - r[3 * k + i]) / output_step_ : 0.0;
    }
  }

  const Departure& departure() const { return departure_; }
  bool stopped() const { return stopped_; }
  std::size_t samples() const { return samples_; }
  double end_time() const { return end_time_; }

  Metrics metrics() const {
    Metrics m = ToMetrics(errors_, model_.track_effort, outputs_);
    if (model_.track_tilt) m.tilt = tilt_;
    return m;
  }

 private:
  const Model& model_;
  double output_step_;
  std::size_t outputs_;  // N, the samples after t = 0
  SampleObserver* observer_;
  StopToken stop_;
  std::size_t components_[6];   // z_L, z_F, the follower's four rotor speeds
  DisturbanceGenerator noise_;  // a sample's held noise (docs/model.md §11)
  DisturbanceInputs held_;      // with a logged manoeuvre: the noise's and the reference's
  bool stopped_ = false;
  bool saturated_ = false;  // a rotor command was saturated at a dense step's end
  Departure departure_;
  std::size_t samples_ = 0;
  double end_time_ = 0.0;
  ErrorAccumulator<double> errors_;  // the Err_z metrics (run_steps.hpp)
  double tilt_ = 0.0;
};

/// The result of a run whose integration ended with `outcome`, its last state `state`, from what
/// its sink saw (simulator.cpp).
RunResult FinishRun(const Model& model, const MetricSink& sink, const IntegrationOutcome& outcome,
                    std::span<const double> state, StopToken stop);

}  // namespace tandemtune::detail
