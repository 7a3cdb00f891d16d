// What the follower measures: the sensor part of the composed closed loop (closed_loop.hpp). Its
// states are its own filters; its measurement is what the follower law sees.
#pragma once

#include <cstddef>
#include <string_view>

#include "tandemtune/core/model.hpp"
#include "tandemtune/core/parts.hpp"

namespace tandemtune::dynamics {

/// The follower's force sensor, read exactly, and its IMU's acceleration through the first-order
/// filter dâ_F/dt = N_a (v̇_F − â_F) (docs/model.md §4). States: â_F [m/s²].
struct ForceImuSensor {
  static constexpr std::string_view kName = "force_imu";
  static constexpr std::size_t kStates = 3;
  static constexpr bool kHasFarEnd = false;

  template <class T, class P>
  static Measurement<T> Measure(const ModelT<P>&, const CouplingReading<T>& r, const T* sensor) {
    Measurement<T> y;
    for (int i = 0; i < 3; ++i) {
      y.force[i] = r.force[i];
      y.accel[i] = sensor[i];
      y.direction[i] = r.direction[i];
      y.direction_rate[i] = r.direction_rate[i];
      y.far_accel[i] = sensor[i];
    }
    return y;
  }

  /// The filter's derivatives, once the follower's acceleration is known.
  template <class T, class P>
  static void Derivatives(const ModelT<P>& m, const T follower_acc[3], const CouplingReading<T>&,
                          const T* sensor, T* dsensor) {
    for (int i = 0; i < 3; ++i) {
      dsensor[i] = m.sensor.accel_filter_rate * (follower_acc[i] - sensor[i]);
    }
  }
};

/// The physical coupling's sensors (docs/model.md §9): the six-axis grip sensor (its force, read
/// in the body frame and rotated back with the follower's own attitude, is the world-frame grip
/// force: both are exact here), the IMU filter of ForceImuSensor, and the grip encoders' beam
/// direction. With `kFarEnd`, a second filter of the same rate N_a gives the far end's
/// acceleration: dâ_far/dt = N_a (v̇_F + L_b d̈ − â_far). States: â_F, and â_far with kFarEnd
/// [m/s²]. Only a law that reads the far end carries that filter: unread, its fast states would
/// still set the stiff integrator's steps.
template <bool kFarEnd>
struct GripSensorT {
  static constexpr std::string_view kName = kFarEnd ? "grip_far_end" : "grip";
  static constexpr bool kHasFarEnd = kFarEnd;
  static constexpr std::size_t kImu = 0, kFar = 3;
  static constexpr std::size_t kStates = kFarEnd ? 6 : 3;

  template <class T, class P>
  static Measurement<T> Measure(const ModelT<P>&, const CouplingReading<T>& r, const T* sensor) {
    Measurement<T> y;
    for (int i = 0; i < 3; ++i) {
      y.force[i] = r.force[i];
      y.accel[i] = sensor[kImu + i];
      y.direction[i] = r.direction[i];
      y.direction_rate[i] = r.direction_rate[i];
      y.far_accel[i] = kFarEnd ? sensor[kFar + i] : sensor[kImu + i];
    }
    return y;
  }

  template <class T, class P>
  static void Derivatives(const ModelT<P>& m, const T follower_acc[3], const CouplingReading<T>& r,
                          const T* sensor, T* dsensor) {
    const P rate = m.sensor.accel_filter_rate, length = 2.0 * m.beam.half_length;
    for (int i = 0; i < 3; ++i) {
      dsensor[kImu + i] = rate * (follower_acc[i] - sensor[kImu + i]);
      if constexpr (kFarEnd) {
        dsensor[kFar + i] =
            rate * (follower_acc[i] + length * r.direction_acc[i] - sensor[kFar + i]);
      }
    }
  }
};

using GripSensor = GripSensorT<false>;
using FarEndGripSensor = GripSensorT<true>;

}  // namespace tandemtune::dynamics
