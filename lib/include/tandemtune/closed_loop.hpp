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

#include <cstddef>
#include <initializer_list>
#include <string>
#include <vector>

#include "tandemtune/coupling.hpp"
#include "tandemtune/follower_law.hpp"
#include "tandemtune/leader_law.hpp"
#include "tandemtune/model.hpp"
#include "tandemtune/sensor.hpp"
#include "tandemtune/vehicle.hpp"

namespace tandemtune::dynamics {

template <class Coupling, class Sensor, class Law>
struct ClosedLoop {
  static constexpr std::size_t kLeader = 0;
  static constexpr std::size_t kFollower = kLeader + vehicle_state::kSize;
  static constexpr std::size_t kReference = kFollower + vehicle_state::kSize;
  static constexpr std::size_t kCoupling = kReference + reference_state::kSize;
  static constexpr std::size_t kSensor = kCoupling + Coupling::kStates;
  static constexpr std::size_t kLaw = kSensor + Sensor::kStates;
  static constexpr std::size_t kSize = kLaw + Law::kStates;

  /// ẋ = f(x); autonomous.
  template <class T>
  static void Derivatives(const Model& m, const T* x, T* dx) {
    const double g = m.gravity;
    const AttitudeCommand<T> leader_cmd =
        LeaderLaw::Derivatives(m, x + kReference, x + kLeader, dx + kReference);
    const auto interaction = Coupling::Interact(m, x, dx + kCoupling);
    T leader_acc[3];
    VehicleDerivatives(m.leader, g, x + kLeader, leader_cmd, interaction.leader, dx + kLeader,
                       leader_acc);
    T sensed[3];
    Coupling::SensedForce(m, x, leader_acc, sensed);
    const Measurement<T> y = Sensor::Measure(m, sensed, x + kSensor);
    const AttitudeCommand<T> follower_cmd = Law::Command(m, y, x + kFollower, x + kLaw, dx + kLaw);
    T follower_acc[3];
    VehicleDerivatives(m.follower, g, x + kFollower, follower_cmd, interaction.follower,
                       dx + kFollower, follower_acc);
    Sensor::Derivatives(m, follower_acc, x + kSensor, dx + kSensor);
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
    double leader_acc[3], force[3];
    ThrustAcceleration(m.leader, m.gravity, x + kLeader, leader_acc);
    Coupling::SensedForce(m, x, leader_acc, force);
    for (double f : force) out[k++] = f;
    out[k++] = x[kLeader + vs::kPos + 2] - x[kFollower + vs::kPos + 2];
    for (std::size_t vehicle : {kLeader, kFollower}) {
      for (std::size_t i = 0; i < 4; ++i) out[k++] = x[vehicle + vs::kRotor + i];
    }
  }
};

/// The article's closed loop: the paper coupling, the exact force sensor with the IMU filter, the
/// admittance law: 50 states.
using PaperAdmittanceLoop = ClosedLoop<PaperCoupling, ForceImuSensor, AdmittanceLaw>;

}  // namespace tandemtune::dynamics
