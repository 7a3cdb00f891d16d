// What the follower measures: the sensor part of the composed closed loop (closed_loop.hpp). Its
// states are its own filters; its measurement is what the follower law sees.
#pragma once

#include <cstddef>

#include "tandemtune/model.hpp"

namespace tandemtune::dynamics {

/// What a force-reading follower law is given: the contact force at the grip [N] and its own
/// acceleration as its IMU reports it [m/s²] (docs/model.md §4).
template <class T>
struct Measurement {
  T force[3];
  T accel[3];
};

/// The follower's force sensor, read exactly, and its IMU's acceleration through the first-order
/// filter dâ_F/dt = N_a (v̇_F − â_F) (docs/model.md §4). States: â_F [m/s²].
struct ForceImuSensor {
  static constexpr std::size_t kStates = 3;

  template <class T>
  static Measurement<T> Measure(const Model&, const T sensed_force[3], const T* sensor) {
    Measurement<T> y;
    for (int i = 0; i < 3; ++i) {
      y.force[i] = sensed_force[i];
      y.accel[i] = sensor[i];
    }
    return y;
  }

  /// The filter's derivatives, once the follower's acceleration is known.
  template <class T>
  static void Derivatives(const Model& m, const T follower_acc[3], const T* sensor, T* dsensor) {
    for (int i = 0; i < 3; ++i) {
      dsensor[i] = m.sensor.accel_filter_rate * (follower_acc[i] - sensor[i]);
    }
  }
};

}  // namespace tandemtune::dynamics
