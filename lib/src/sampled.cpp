#include "tandemtune/core/sampled.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>

#include "metric_sink.hpp"
#include "tandemtune/core/closed_loop.hpp"
#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/internal/run_steps.hpp"
#include "tandemtune/core/part_lists.hpp"

namespace tandemtune {
namespace {

// The scenario's loop with its follower law replaced by the held commands of a sampled
// controller; its sensor stays the one the scenario's law is given.
template <class Loop>
using SampledLoopOf = dynamics::ClosedLoop<typename Loop::Coupling, typename Loop::Sensor,
                                           dynamics::HeldCommandLawT<Loop::Sensor::kHasFarEnd>,
                                           typename Loop::Preflight>;

// Its composition, built once: what the sink, the observer's signals and the result read through
// the model (no Jacobian: nothing linearises a sampled loop).
template <class SilLoop>
const Composition& SampledComposition(const Composition& of) {
  static const StateLayout kLayout = SilLoop::MakeLayout();
  static const Composition kComposition = [&of] {
    Composition c;
    c.coupling = of.coupling;
    c.sensor = of.sensor;
    c.law = SilLoop::Law::kName;
    c.layout = &kLayout;
    c.has_beam = of.has_beam;
    c.coupling_states = of.coupling_states;
    c.derivatives = [](const Model& m, const double* x, double* dx, const DisturbanceInputs* in) {
      SilLoop::Derivatives(m, x, dx, in);
    };
    c.initialize = [](const Model& m, double* x) { SilLoop::Initialize(m, x); };
    c.signals = [](const Model& m, const double* x, double* out) { SilLoop::Signals(m, x, out); };
    c.tilt = [](const Model& m, const double* x) { return SilLoop::Tilt(m, x); };
    c.divergence = [](const Model& m, const double* x) { return SilLoop::Divergence(m, x); };
    return c;
  }();
  return kComposition;
}

template <class Loop>
RunResult Fly(const Model& scenario_model, const SimulationParams& numerics,
              SampledController& controller, const SampledRunOptions& options,
              SampleObserver* observer, StopToken stop) {
  using SilLoop = SampledLoopOf<Loop>;
  using Held = typename SilLoop::Law;
  namespace vs = vehicle_state;
  Model model = scenario_model;
  const Composition& composition = SampledComposition<SilLoop>(*scenario_model.composition);
  model.composition = &composition;
  model.layout = composition.layout;

  constexpr std::size_t n = SilLoop::kSize;
  std::array<double, n> x{}, k1{}, k2{}, k3{}, k4{}, tmp{};
  SilLoop::Initialize(model, x.data());
  if (options.settled_sensors) {  // every filter of the sensor block filters the acceleration
    for (std::size_t j = 0; j < SilLoop::Sensor::kStates; ++j) {
      x[SilLoop::kSensor + j] = model.disturbance.accel_bias[j % 3];
    }
  }
  detail::MetricSink sink(model, numerics, observer, stop);
  IntegrationOutcome outcome;
  const auto outputs =
      static_cast<std::size_t>(std::llround(numerics.horizon / numerics.output_step));
  const double period = 1.0 / options.rate_hz;
  const DisturbanceInputs* held = sink.Inputs();

  // The controller's sample at the current state: what the law would be given, then its
  // commands into the held block.
  const auto sample = [&] {
    const dynamics::Measurement<double> y = SilLoop::Measure(model, x.data(), held);
    ControllerReadings r;
    for (int i = 0; i < 3; ++i) {
      r.force[i] = y.force[i];
      r.accel[i] = y.accel[i];
      r.vel[i] = x[SilLoop::kFollower + vs::kVel + i];
      r.pos[i] = x[SilLoop::kFollower + vs::kPos + i];
      r.direction[i] = y.direction[i];
      r.direction_rate[i] = y.direction_rate[i];
      r.far_accel[i] = y.far_accel[i];
    }
    r.payload = options.payload;
    const ControllerCommands c = controller.Step(r);
    x[SilLoop::kLaw + Held::kRoll] = c.roll;
    x[SilLoop::kLaw + Held::kPitch] = c.pitch;
    x[SilLoop::kLaw + Held::kCollective] = c.collective;
  };
  // RK4 from t0 to t1 in equal steps no longer than max_step; the held commands do not move.
  const auto advance = [&](double t0, double t1) {
    const double span = t1 - t0;
    const auto steps =
        std::max<long>(1, static_cast<long>(std::ceil(span / options.max_step - 1e-9)));
    const double h = span / static_cast<double>(steps);
    const auto f = [&](const double* at, double* dx) { SilLoop::Derivatives(model, at, dx, held); };
    for (long s = 0; s < steps; ++s) {
      f(x.data(), k1.data());
      Rk4Step(f, x.data(), k1.data(), k2.data(), k3.data(), k4.data(), tmp.data(), n, h);
    }
    outcome.stats.steps += steps;
    outcome.stats.rhs_evals += 4 * steps;
  };

  controller.Reset();
  if (sink.CheckState(x) && sink.OnSample(0, 0.0, x)) {
    sample();  // the controller's sample j = 0 at t = 0
    std::size_t j = 1, k = 0;
    double t = 0.0;
    while (k < outputs) {
      // The instants as integer multiples, never accumulated; two within 1e-9 relative coincide.
      const double controller_at = static_cast<double>(j) * period;
      const double output_at = static_cast<double>(k + 1) * numerics.output_step;
      const bool together = std::abs(controller_at - output_at) <= 1e-9 * output_at;
      const double next = together ? output_at : std::min(controller_at, output_at);
      advance(t, next);
      t = next;
      if (together || output_at < controller_at) {
        ++k;  // the output sample first: it advances the held noise over [t_k, t_{k+1})
        if (!sink.CheckState(x) || !sink.OnSample(k, output_at, x)) break;
      }
      if (together || controller_at < output_at) {
        if (k < outputs) sample();
        ++j;
      }
    }
  }
  return detail::FinishRun(model, sink, outcome, x, stop);
}

}  // namespace

Status SampledRunProblem(const Model& model, const SampledRunOptions& options) {
  if (!std::isfinite(options.rate_hz) || !(options.rate_hz > 0.0)) {
    return Status::InvalidField(
        "rate_hz", fmt::format("must be positive and finite (got {})", options.rate_hz));
  }
  if (!std::isfinite(options.max_step) || !(options.max_step > 0.0)) {
    return Status::InvalidField(
        "max_step", fmt::format("must be positive and finite (got {})", options.max_step));
  }
  if (!dynamics::WithLibraryLoop(model.composition->builtin, [](auto) {})) {
    return Status::Invalid(
        fmt::format("follower.law: {} is registered outside the library and has no sampled form",
                    model.composition->law));
  }
  return {};
}

RunResult SimulateSampled(const Model& model, const SimulationParams& numerics,
                          SampledController& controller, const SampledRunOptions& options,
                          SampleObserver* observer, StopToken stop) {
  RunResult result;
  dynamics::WithLibraryLoop(model.composition->builtin, [&](auto loop) {
    result = Fly<decltype(loop)>(model, numerics, controller, options, observer, stop);
  });
  return result;
}

}  // namespace tandemtune
