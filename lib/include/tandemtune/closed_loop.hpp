// The closed loop composed of its parts (docs/design.md): the two vehicles, the leader's law with
// its reference, a coupling, the follower's sensor and its law. Each part declares its states and
// its right-hand side; ClosedLoop lays their blocks out one after the other at compile time and
// evaluates them in the order the information flows:
//
//   reference + leader law → leader's command
//   coupling               → wrenches on the vehicles (and the coupling's own derivatives)
//   leader vehicle         → its acceleration
//   coupling               → what the follower's sensor is exposed to
//   sensor                 → the measurement
//   follower law           → follower's command (and the law's derivatives)
//   follower vehicle       → its acceleration
//   sensor                 → its filters' derivatives
//
// Templated on the scalar type; no allocation, no I/O, no throws. Adding a coupling, a sensor or a
// law is adding a part and a SystemKind, not editing this function.
#pragma once

#include <algorithm>
#include <cstddef>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "tandemtune/beam.hpp"
#include "tandemtune/coupling.hpp"
#include "tandemtune/disturbance.hpp"
#include "tandemtune/follower_law.hpp"
#include "tandemtune/leader_law.hpp"
#include "tandemtune/model.hpp"
#include "tandemtune/sensor.hpp"
#include "tandemtune/vehicle.hpp"

namespace tandemtune::dynamics {

template <class Coupling, class Sensor, class Law>
struct ClosedLoop {
  static_assert(Sensor::kHasFarEnd || !Law::kReadsFarEnd,
                "a law that reads the far end needs a sensor that filters it");
  static constexpr std::size_t kLeader = 0;
  static constexpr std::size_t kFollower = kLeader + vehicle_state::kSize;
  static constexpr std::size_t kReference = kFollower + vehicle_state::kSize;
  static constexpr std::size_t kCoupling = kReference + reference_state::kSize;
  static constexpr std::size_t kSensor = kCoupling + Coupling::kStates;
  static constexpr std::size_t kLaw = kSensor + Sensor::kStates;
  static constexpr std::size_t kSize = kLaw + Law::kStates;

  /// ẋ = f(x) on the design model; on a sample's truth with disturbances (docs/model.md §11)
  /// their constant parts, and with `in` the values held over the current output interval.
  template <class T, class P>
  static void Derivatives(const ModelT<P>& m, const T* x, T* dx,
                          const DisturbanceInputsT<P>* in = nullptr) {
    const P g = m.gravity;
    const DisturbanceModelT<P>& d = m.disturbance;
    const AttitudeCommand<T> leader_cmd = LeaderCommand(m, x, dx, in);
    const auto interaction =
        Coupling::Interact(m, x + kLeader, x + kFollower, x + kCoupling, dx + kCoupling);
    const Wrench<T>* on_leader = interaction.Leader();
    const Wrench<T>* on_follower = interaction.Follower();
    std::optional<Wrench<T>> leader_wind, follower_wind;  // built only in a wind
    if (d.active && d.wind) {  // the drags on the air-relative velocities (M54)
      T air[3];
      for (std::size_t i = 0; i < 3; ++i) {
        air[i] = T(d.wind_mean[i] + (in != nullptr ? in->gust[i] : P(0.0)));
      }
      on_leader = AddDrag(d.drag, air, x + kLeader, on_leader, leader_wind.emplace());
      on_follower = AddDrag(d.drag, air, x + kFollower, on_follower, follower_wind.emplace());
      Coupling::AddPayloadDrag(m, d.beam_drag, air, x + kCoupling, dx + kCoupling);
    }
    T leader_acc[3];
    VehicleDerivatives(m.leader, g, x + kLeader, leader_cmd, on_leader, dx + kLeader, leader_acc);
    const CouplingReading<T> reading = Coupling::Sense(m, interaction, dx + kCoupling, leader_acc);
    Measurement<T> y = Sensor::Measure(m, reading, x + kSensor);
    if (d.active) {  // the force sensor's bias and noise (M53)
      for (std::size_t i = 0; i < 3; ++i) {
        y.force[i] += d.force_bias[i] + (in != nullptr ? in->force[i] : P(0.0));
      }
    }
    const AttitudeCommand<T> follower_cmd =
        Law::Command(m, y, x + kFollower, x + kLaw, dx + kLaw, x + kLeader);
    T follower_acc[3];
    VehicleDerivatives(m.follower, g, x + kFollower, follower_cmd, on_follower, dx + kFollower,
                       follower_acc);
    if (d.active) {  // what the accelerometer reads: bias and noise on v̇_F (M53)
      for (std::size_t i = 0; i < 3; ++i) {
        follower_acc[i] += d.accel_bias[i] + (in != nullptr ? in->accel[i] : P(0.0));
      }
    }
    Sensor::Derivatives(m, follower_acc, reading, x + kSensor, dx + kSensor);
  }

  /// The leader's command; its law sees its position through the GPS-like noise (M53) where a
  /// sample has one, and the true state otherwise.
  template <class T, class P>
  static AttitudeCommand<T> LeaderCommand(const ModelT<P>& m, const T* x, T* dx,
                                          const DisturbanceInputsT<P>* in) {
    const DisturbanceModelT<P>& d = m.disturbance;
    if (!(d.active && in != nullptr && d.leader_noise > 0.0)) {
      return LeaderLaw::Derivatives(m, x + kReference, x + kLeader, dx + kReference);
    }
    T seen[vehicle_state::kSize];
    std::copy(x + kLeader, x + kLeader + vehicle_state::kSize, seen);
    for (std::size_t i = 0; i < 3; ++i) seen[vehicle_state::kPos + i] += in->leader_position[i];
    return LeaderLaw::Derivatives(m, x + kReference, seen, dx + kReference);
  }

  /// `base` plus the drag c (air − v) of the vehicle with state block `vehicle`, into `out` [N].
  template <class T, class P>
  static const Wrench<T>* AddDrag(const P& drag, const T air[3], const T* vehicle,
                                  const Wrench<T>* base, Wrench<T>& out) {
    for (std::size_t i = 0; i < 3; ++i) {
      out.force[i] = drag * (air[i] - vehicle[vehicle_state::kVel + i]);
      out.torque[i] = T(0.0);
      if (base != nullptr) {
        out.force[i] += base->force[i];
        out.torque[i] = base->torque[i];
      }
    }
    return &out;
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
    Coupling::AddSignals(signals);
    return StateLayout(kSize,
                       {{"leader", kLeader, vehicle_state::kSize},
                        {"follower", kFollower, vehicle_state::kSize},
                        {"reference", kReference, reference_state::kSize},
                        {"coupling", kCoupling, Coupling::kStates},
                        {"sensor", kSensor, Sensor::kStates},
                        {"follower_law", kLaw, Law::kStates}},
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
    const auto interaction = Coupling::Interact(m, x + kLeader, x + kFollower, x + kCoupling, down);
    ThrustAcceleration(m.leader, m.gravity, x + kLeader, leader_acc, interaction.Leader());
    const CouplingReading<double> reading = Coupling::Sense(m, interaction, down, leader_acc);
    for (double f : reading.force) out[k++] = f;
    out[k++] = x[kLeader + vs::kPos + 2] - x[kFollower + vs::kPos + 2];
    for (std::size_t vehicle : {kLeader, kFollower}) {
      for (std::size_t i = 0; i < 4; ++i) out[k++] = x[vehicle + vs::kRotor + i];
    }
    Coupling::WriteSignals(m, x + kFollower, interaction, out + k);
  }

  /// docs/model.md §4, §9: both vehicles at rest and level at their start points, rotors at ω_h,
  /// r_d at the leader's start, the coupling's and the law's own initial states, filters at zero.
  static void Initialize(const Model& m, double* x) {
    namespace vs = vehicle_state;
    std::fill(x, x + kSize, 0.0);
    for (std::size_t i = 0; i < 3; ++i) {
      x[kLeader + vs::kPos + i] = m.reference.start[i];
      x[kFollower + vs::kPos + i] = m.follower_start[i];
      x[kReference + reference_state::kPos + i] = m.reference.start[i];
    }
    for (std::size_t i = 0; i < 4; ++i) {
      x[kLeader + vs::kRotor + i] = m.leader.hover_speed;
      x[kFollower + vs::kRotor + i] = m.follower.hover_speed;
    }
    Coupling::Initialize(m, x + kCoupling);
    Law::Initialize(m, x + kLaw);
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

/// The article's closed loop: the paper coupling, the exact force sensor with the IMU filter, the
/// admittance (force) law: 50 states.
using PaperForceLoop = ClosedLoop<PaperCoupling, ForceImuSensor, AdmittanceLaw>;
using PaperPositionLoop = ClosedLoop<PaperCoupling, ForceImuSensor, PositionLaw>;
/// The physical coupling (docs/model.md §9) with each follower law: 66, 66 and 57 states.
using PhysicalForceLoop = ClosedLoop<PhysicalCoupling, GripSensor, AdmittanceLaw>;
using PhysicalFarEndLoop = ClosedLoop<PhysicalCoupling, FarEndGripSensor, FarEndLaw>;
using PhysicalPositionLoop = ClosedLoop<PhysicalCoupling, GripSensor, PositionLaw>;

/// Calls f with a value of the composed loop type of `kind` (a tag: its members are static), so
/// that one switch serves every function that depends on the composition.
template <class F>
inline decltype(auto) WithLoop(SystemKind kind, F&& f) {
  switch (kind) {
    case SystemKind::kPaperPosition:
      return f(PaperPositionLoop{});
    case SystemKind::kPhysicalForce:
      return f(PhysicalForceLoop{});
    case SystemKind::kPhysicalFarEnd:
      return f(PhysicalFarEndLoop{});
    case SystemKind::kPhysicalPosition:
      return f(PhysicalPositionLoop{});
    case SystemKind::kPaperForce:
      break;
  }
  return f(PaperForceLoop{});
}

}  // namespace tandemtune::dynamics
