// The closed loop composed of its parts (docs/design.md): the two vehicles, the leader's law with
// its reference, a coupling, the follower's sensor and its law. Each part declares its states and
// its right-hand side; ClosedLoop lays their blocks out one after the other at compile time and
// evaluates them in the order the information flows:
//
//   reference + leader law → leader's command
//   coupling               → wrenches on the vehicles (and the coupling's own derivatives)
//   leader vehicle         → its acceleration
//   coupling               → what the follower's sensor is exposed to
//   sensor                 → the measurement (and the disturbances' force error)
//   follower law           → follower's command (and the law's derivatives)
//   follower vehicle       → its acceleration
//   sensor                 → its filters' derivatives
//
// Templated on the scalar type; no allocation, no I/O, no throws. Adding a coupling, a sensor, a
// law or a disturbance is adding a part (parts.hpp) and its entry in a list (part_lists.hpp), not
// editing this function.
#pragma once

#include <algorithm>
#include <cstddef>
#include <initializer_list>
#include <string>
#include <type_traits>
#include <vector>

#include "tandemtune/core/beam.hpp"
#include "tandemtune/core/coupling.hpp"
#include "tandemtune/core/disturbance_parts.hpp"
#include "tandemtune/core/follower_law.hpp"
#include "tandemtune/core/leader_law.hpp"
#include "tandemtune/core/linear_ports.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/parts.hpp"
#include "tandemtune/core/sensor.hpp"
#include "tandemtune/core/vehicle.hpp"

namespace tandemtune::dynamics {

/// The right-hand side without the linear analysis's inputs and outputs (Derivatives).
struct NoPorts {
  static constexpr bool kOn = false;
};

/// The linear analysis's inputs u (port::kInputs values) and outputs y (port::kOutputs): where
/// linear_ports.hpp says, each input is added and each output read (PortDerivatives).
template <class T>
struct Ports {
  static constexpr bool kOn = true;
  const T* u;
  T* y;
};

/// The composed loop of a coupling, the sensor it gives the law (TheCoupling::SensorFor) and a
/// follower law, with the leader's law, the disturbances and (to come) a pre-flight routine.
template <CouplingPart TheCoupling, SensorPart TheSensor, FollowerLawPart TheLaw,
          PreflightPart ThePreflight = NoPreflight>
struct ClosedLoop {
  static_assert(TheSensor::kHasFarEnd || !TheLaw::kReadsFarEnd,
                "a law that reads the far end needs a sensor that filters it");
  static_assert(TheCoupling::kHasBeam || !TheLaw::kNeedsBeam,
                "a law that needs the beam composes only with a coupling that has one");
  using Coupling = TheCoupling;
  using Sensor = TheSensor;
  using Law = TheLaw;
  using Preflight = ThePreflight;
  static constexpr std::size_t kLeader = 0;
  static constexpr std::size_t kFollower = kLeader + vehicle_state::kSize;
  static constexpr std::size_t kReference = kFollower + vehicle_state::kSize;
  static constexpr std::size_t kCoupling = kReference + reference_state::kSize;
  static constexpr std::size_t kSensor = kCoupling + Coupling::kStates;
  static constexpr std::size_t kLaw = kSensor + Sensor::kStates;
  static constexpr std::size_t kPreflight = kLaw + Law::kStates;
  static constexpr std::size_t kSize = kPreflight + Preflight::kStates;

  /// ẋ = f(x) on the design model; on a sample's truth with disturbances (docs/model.md §11)
  /// their constant parts, and with `in` the values held over the current output interval.
  template <class T, class P>
  static void Derivatives(const ModelT<P>& m, const T* x, T* dx,
                          const DisturbanceInputsT<P>* in = nullptr) {
    Evaluate(m, x, dx, in, NoPorts{});
  }

  /// The right-hand side of the design model with the linear analysis's inputs u added and its
  /// outputs y read (linear_ports.hpp, docs/analysis.md); at u = 0, dx is Derivatives' own.
  template <class T, class P>
  static void PortDerivatives(const ModelT<P>& m, const T* x, const T* u, T* dx, T* y) {
    Evaluate(m, x, dx, static_cast<const DisturbanceInputsT<P>*>(nullptr), Ports<T>{u, y});
  }

  template <class T, class P, class WithPorts>
  [[gnu::always_inline]] static void Evaluate(const ModelT<P>& m, const T* x, T* dx,
                                              const DisturbanceInputsT<P>* in,
                                              const WithPorts& ports) {
    Sensed(
        m, x, dx, in,
        [&](const Measurement<T>& y, const Wrench<T>* on_follower,
            const CouplingReading<T>& reading, const EulerTrig<T>& follower_trig)
            __attribute__((always_inline)) {
              AttitudeCommand<T> follower_cmd =
                  Law::Command(m, y, x + kFollower, x + kLaw, dx + kLaw, x + kLeader);
              if constexpr (WithPorts::kOn) {  // the follower's loops broken at its commands
                namespace vs = vehicle_state;
                const T* u = ports.u;
                T* out = ports.y;
                out[port::kFollowerCollectiveCmd] = follower_cmd.collective;
                out[port::kFollowerPitchCmd] = follower_cmd.pitch;
                out[port::kFollowerRollCmd] = follower_cmd.roll;
                out[port::kErrZ] = x[kLeader + vs::kPos + 2] - x[kFollower + vs::kPos + 2];
                out[port::kLeaderZ] = x[kLeader + vs::kPos + 2];
                out[port::kFollowerZ] = x[kFollower + vs::kPos + 2];
                follower_cmd.collective += u[port::kFollowerCollective];
                follower_cmd.pitch += u[port::kFollowerPitch];
                follower_cmd.roll += u[port::kFollowerRoll];
              }
              T follower_acc[3];
              VehicleDerivatives(m.follower, m.gravity, x + kFollower, follower_trig, follower_cmd,
                                 on_follower, dx + kFollower, follower_acc);
              ForEachPart(
                  Disturbances{}, [&](auto d) __attribute__((always_inline)) {
                    decltype(d)::Acceleration(m, Held<decltype(d)>(in), follower_acc);
                  });
              Sensor::Derivatives(m, follower_acc, reading, x + kSensor, dx + kSensor);
            },
        ports);
  }

  /// What the follower law is given at state x (docs/model.md §4, §9): the sensor's measurement
  /// with the disturbances' force error, as Derivatives hands it to the law. For a controller
  /// sampled outside the loop (SimulateSampled, sampled.hpp).
  static Measurement<double> Measure(const Model& m, const double* x,
                                     const DisturbanceInputs* in = nullptr) {
    double dx[kSize];
    Measurement<double> measured{};
    Sensed(m, x, dx, in,
           [&](const Measurement<double>& y, const Wrench<double>*, const CouplingReading<double>&,
               const EulerTrig<double>&) { measured = y; });
    return measured;
  }

  /// The first half of Derivatives, up to the follower law: the leader's command and motion, the
  /// coupling's wrenches with the disturbances', and what the sensor measures; then
  /// `then(y, wrench on the follower, coupling reading, the follower's EulerTrig)` with
  /// everything still in scope. Each vehicle's sines and cosines are computed once, here.
  template <class T, class P, class Then, class WithPorts = NoPorts>
  [[gnu::always_inline]] static void Sensed(const ModelT<P>& m, const T* x, T* dx,
                                            const DisturbanceInputsT<P>* in, Then&& then,
                                            const WithPorts& ports = {}) {
    const P g = m.gravity;
    AttitudeCommand<T> leader_cmd = LeaderCommand(m, x, dx, in);
    if constexpr (WithPorts::kOn) {
      // The leader's loop broken at its collective; the target height enters the shaping filter
      // r̈_d = ω_n² (r_target − r_d) − 2 ζ ω_n ṙ_d (docs/model.md §3) as ω_n² u.
      ports.y[port::kLeaderCollectiveCmd] = leader_cmd.collective;
      leader_cmd.collective += ports.u[port::kLeaderCollective];
      const P wn2 = m.reference.shaping_omega * m.reference.shaping_omega;
      dx[kReference + reference_state::kVel + 2] += wn2 * ports.u[port::kReferenceZ];
    }
    const EulerTrig<T> leader_trig(x + kLeader), follower_trig(x + kFollower);
    const auto interaction = Coupling::Interact(m, x + kLeader, x + kFollower, x + kCoupling,
                                                dx + kCoupling, leader_trig, follower_trig);
    const Wrench<T>* on_leader = interaction.Leader();
    const Wrench<T>* on_follower = interaction.Follower();
    WrenchSlot<T> store[Disturbances::kSize][2];  // built only where a part acts
    std::size_t part = 0;
    ForEachPart(
        Disturbances{}, [&](auto d) __attribute__((always_inline)) {
          decltype(d)::template Wrenches<Coupling>(m, Held<decltype(d)>(in), x + kLeader,
                                                   x + kFollower, x + kCoupling, dx + kCoupling,
                                                   on_leader, on_follower, store[part++]);
        });
    // The gust's wrenches live as long as the vehicles read them; without ports there are none.
    [[maybe_unused]] std::conditional_t<WithPorts::kOn, WrenchSlot<T>[2], NoPorts> gust;
    if constexpr (WithPorts::kOn) {
      // A gust u through the drags (docs/model.md §11): c u on each vehicle, c_b u on the beam.
      // Only the gust's force: the design model carries no drag on the vehicles' own motion.
      const T* air = ports.u + port::kWindX;
      const P drag = m.disturbance.drag;
      on_leader = AddGust(drag, air, on_leader, gust[0].Make());
      on_follower = AddGust(drag, air, on_follower, gust[1].Make());
      // AddPayloadDrag adds c_b (air − v_b); with −c_b and still air it adds c_b v_b back, so
      // the two add c_b u exactly, value and derivatives.
      const T still[3] = {T(0.0), T(0.0), T(0.0)};
      Coupling::AddPayloadDrag(m, m.disturbance.beam_drag, air, x + kCoupling, dx + kCoupling);
      Coupling::AddPayloadDrag(m, P(-m.disturbance.beam_drag), still, x + kCoupling,
                               dx + kCoupling);
    }
    T leader_acc[3];
    VehicleDerivatives(m.leader, g, x + kLeader, leader_trig, leader_cmd, on_leader, dx + kLeader,
                       leader_acc);
    const CouplingReading<T> reading = Coupling::Sense(m, interaction, dx + kCoupling, leader_acc);
    Measurement<T> y = Sensor::Measure(m, reading, x + kSensor);
    ForEachPart(
        Disturbances{}, [&](auto d) __attribute__((always_inline)) {
          decltype(d)::Measurement(m, Held<decltype(d)>(in), y.force);
        });
    if constexpr (WithPorts::kOn) {
      for (std::size_t i = 0; i < 3; ++i) y.force[i] += ports.u[port::kForceX + i];
    }
    then(static_cast<const Measurement<T>&>(y), on_follower, reading, follower_trig);
  }

  /// `base` plus the force c u of a gust u [N], into `out`.
  template <class T, class P>
  [[gnu::always_inline]] static const Wrench<T>* AddGust(const P& drag, const T air[3],
                                                         const Wrench<T>* base, Wrench<T>& out) {
    for (std::size_t i = 0; i < 3; ++i) {
      out.force[i] = drag * air[i];
      out.torque[i] = T(0.0);
      if (base != nullptr) {
        out.force[i] += base->force[i];
        out.torque[i] = base->torque[i];
      }
    }
    return &out;
  }

  /// Disturbance D's held values over the current interval, or nullptr without any.
  template <class D, class P>
  [[gnu::always_inline]] static const P* Held(const DisturbanceInputsT<P>* in) {
    return in != nullptr ? in->template Of<D>() : nullptr;
  }

  /// The leader's command; its law sees its position through the disturbances that move it
  /// (M53) where a sample has them, and the true state otherwise.
  template <class T, class P>
  static AttitudeCommand<T> LeaderCommand(const ModelT<P>& m, const T* x, T* dx,
                                          const DisturbanceInputsT<P>* in) {
    using Noise = LeaderPositionNoise;
    const P* logged = in != nullptr ? in->reference_velocity : nullptr;
    if (!Noise::Moves(m, Held<Noise>(in))) {
      return LeaderLaw::Derivatives(m, x + kReference, x + kLeader, dx + kReference, logged);
    }
    T seen[vehicle_state::kSize];
    std::copy(x + kLeader, x + kLeader + vehicle_state::kSize, seen);
    ForEachPart(
        Disturbances{}, [&](auto d) __attribute__((always_inline)) {
          decltype(d)::LeaderView(m, Held<decltype(d)>(in), seen);
        });
    return LeaderLaw::Derivatives(m, x + kReference, seen, dx + kReference, logged);
  }

  /// The layout: the blocks, and the signals Signals() computes (the time-series columns of
  /// docs/cli.md: positions, velocities and attitudes of both vehicles, the force the follower's
  /// sensor is exposed to, Err_z, the rotor speeds).
  static StateLayout MakeLayout() {
    std::vector<SignalInfo> signals;
    const auto both = [&](const char* what, std::initializer_list<const char*> axes,
                          const char* unit, const char* suffix) {
      for (const char* who : {"leader", "follower"}) {
        for (const char* axis : axes) {
          signals.push_back({std::string(who) + "_" + what + axis + "_" + suffix, unit});
        }
      }
    };
    both("", {"x", "y", "z"}, "m", "m");
    both("v", {"x", "y", "z"}, "m/s", "mps");
    both("", {"roll", "pitch", "yaw"}, "rad", "rad");
    for (const char* axis : {"x", "y", "z"}) {
      signals.push_back({std::string("contact_force_") + axis + "_N", "N"});
    }
    signals.push_back({"err_z_m", "m"});
    both("rotor", {"1", "2", "3", "4"}, "rpm", "rpm");
    if constexpr (requires { Law::AddSignals(signals); }) Law::AddSignals(signals);
    Coupling::AddSignals(signals);
    return StateLayout(kSize,
                       {{"leader", kLeader, vehicle_state::kSize},
                        {"follower", kFollower, vehicle_state::kSize},
                        {"reference", kReference, reference_state::kSize},
                        {"coupling", kCoupling, Coupling::kStates},
                        {"sensor", kSensor, Sensor::kStates},
                        {"follower_law", kLaw, Law::kStates},
                        {"preflight", kPreflight, Preflight::kStates}},
                       std::move(signals));
  }

  /// The signals of MakeLayout() at state x, into out.
  static void Signals(const Model& m, const double* x, double* out) {
    namespace vs = vehicle_state;
    std::size_t k = 0;
    for (std::size_t block : {vs::kPos, vs::kVel, vs::kEuler}) {
      for (std::size_t vehicle : {kLeader, kFollower}) {
        for (std::size_t i = 0; i < 3; ++i) out[k++] = x[vehicle + block + i];
      }
    }
    double leader_acc[3], down[Coupling::kStates + 1];
    const EulerTrig<double> leader_trig(x + kLeader), follower_trig(x + kFollower);
    const auto interaction = Coupling::Interact(m, x + kLeader, x + kFollower, x + kCoupling, down,
                                                leader_trig, follower_trig);
    ThrustAcceleration(m.leader, m.gravity, x + kLeader, leader_trig, leader_acc,
                       interaction.Leader());
    const CouplingReading<double> reading = Coupling::Sense(m, interaction, down, leader_acc);
    for (double f : reading.force) out[k++] = f;
    out[k++] = x[kLeader + vs::kPos + 2] - x[kFollower + vs::kPos + 2];
    for (std::size_t vehicle : {kLeader, kFollower}) {
      for (std::size_t i = 0; i < 4; ++i) out[k++] = x[vehicle + vs::kRotor + i];
    }
    if constexpr (requires { Law::WriteSignals(m, x + kLaw, out + k); }) {
      k += Law::WriteSignals(m, x + kLaw, out + k);  // a law's own signals, where it has some
    }
    Coupling::WriteSignals(m, x + kFollower, interaction, out + k);
  }

  /// docs/model.md §3, §4, §9: both vehicles level at their start points, at rest (or moving
  /// together at a logged manoeuvre's start velocity), rotors at ω_h, r_d at the leader's start,
  /// the coupling's and the law's own initial states, filters at zero.
  static void Initialize(const Model& m, double* x) {
    namespace vs = vehicle_state;
    std::fill(x, x + kSize, 0.0);
    for (std::size_t i = 0; i < 3; ++i) {
      x[kLeader + vs::kPos + i] = m.reference.start[i];
      x[kFollower + vs::kPos + i] = m.follower_start[i];
      x[kReference + reference_state::kPos + i] = m.reference.start[i];
      x[kLeader + vs::kVel + i] = m.start_velocity[i];
      x[kFollower + vs::kVel + i] = m.start_velocity[i];
    }
    for (std::size_t i = 0; i < 4; ++i) {
      x[kLeader + vs::kRotor + i] = m.leader.hover_speed;
      x[kFollower + vs::kRotor + i] = m.follower.hover_speed;
    }
    Coupling::Initialize(m, x + kCoupling);
    Law::Initialize(m, x + kLaw);
    Preflight::Initialize(m, x + kPreflight);
  }

  /// The beam's tilt from the horizontal at state x [rad] (docs/model.md §5).
  static double Tilt(const Model& m, const double* x) {
    return Coupling::Tilt(m, x + kLeader, x + kFollower, x + kCoupling);
  }

  /// Why x left the coupling's valid region, or none.
  static Departure Divergence(const Model& m, const double* x) {
    return Coupling::Divergence(m, x + kLeader, x + kFollower, x + kCoupling);
  }
};

/// The loop of a coupling and a law, with the sensor the coupling gives that law.
template <CouplingPart C, FollowerLawPart L>
using LoopOf = ClosedLoop<C, typename C::template SensorFor<L>, L>;

/// Whether law L composes with coupling C (a law that needs the beam, with a coupling that has
/// one).
template <class C, class L>
inline constexpr bool kComposes = C::kHasBeam || !L::kNeedsBeam;

}  // namespace tandemtune::dynamics
