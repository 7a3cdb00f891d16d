// The disturbances of a Monte Carlo sample's truth as parts of the closed loop (docs/model.md §11,
// docs/design.md "Parts"). Each declares the values it is held over an output interval (kInputs;
// DisturbanceGenerator draws them, disturbance.hpp) and the seams it acts at, which ClosedLoop
// calls in the order the information flows:
//
//   LeaderView   the leader's law sees its position through the part
//   Wrenches     forces on the vehicles and the beam
//   Measurement  the follower's force reading
//   Acceleration what the follower's accelerometer reads
//
// A seam a part does not act at is DisturbanceSeams' no-op. The design model has none active, so
// its right-hand side, and with it every nominal byte, is the undisturbed loop's.
#pragma once

#include <algorithm>
#include <cstddef>
#include <new>
#include <string_view>
#include <type_traits>

#include "tandemtune/core/model.hpp"
#include "tandemtune/core/parts.hpp"
#include "tandemtune/core/vehicle.hpp"

namespace tandemtune::dynamics {

/// Room for a wrench a disturbance builds only where it acts: nothing is written until Make(). (An
/// array of std::optional was zeroed whole on every evaluation, 448 bytes of the scalar path's
/// right-hand side.) The wrench types are trivially destructible, so nothing is undone.
template <class T>
class WrenchSlot {
 public:
  static_assert(std::is_trivially_destructible_v<Wrench<T>>);
  WrenchSlot() {}
  WrenchSlot(const WrenchSlot&) = delete;
  WrenchSlot& operator=(const WrenchSlot&) = delete;
  Wrench<T>& Make() { return *::new (static_cast<void*>(&wrench_)) Wrench<T>; }

 private:
  union {
    Wrench<T> wrench_;
  };
};

/// The no-op seams a disturbance inherits and hides where it acts.
struct DisturbanceSeams {
  template <class T, class P>
  [[gnu::always_inline]] static void LeaderView(const ModelT<P>&, const P*, T*) {}
  template <class Coupling, class T, class P>
  [[gnu::always_inline]] static void Wrenches(const ModelT<P>&, const P*, const T*, const T*,
                                              const T*, T*, const Wrench<T>*&, const Wrench<T>*&,
                                              WrenchSlot<T> (&)[2]) {}
  template <class T, class P>
  [[gnu::always_inline]] static void Measurement(const ModelT<P>&, const P*, T*) {}
  template <class T, class P>
  [[gnu::always_inline]] static void Acceleration(const ModelT<P>&, const P*, T*) {}

 protected:
  /// v += bias + the held noise (none without `held`), in a sample that has disturbances.
  template <class T, class P>
  [[gnu::always_inline]] static void AddBiasAndNoise(const ModelT<P>& m, const AxesOf<P>& bias,
                                                     const P* held, T* v) {
    if (!m.disturbance.active) return;
    for (std::size_t i = 0; i < 3; ++i) v[i] += bias[i] + (held != nullptr ? held[i] : P(0.0));
  }
};

/// The leader's GPS-like position noise σ_p (M53): its law sees p_L + n [m]. Held: n (3).
struct LeaderPositionNoise : DisturbanceSeams {
  static constexpr std::string_view kName = "leader_position_noise";
  static constexpr std::size_t kInputs = 3;

  /// `seen` is the leader's vehicle block as its law reads it; `held` nullptr: no noise drawn.
  template <class T, class P>
  [[gnu::always_inline]] static void LeaderView(const ModelT<P>& m, const P* held, T* seen) {
    if (!Moves(m, held)) return;
    for (std::size_t i = 0; i < 3; ++i) seen[vehicle_state::kPos + i] += held[i];
  }
  /// Whether LeaderView changes anything (the law then reads a copy of the leader's block).
  template <class P>
  [[gnu::always_inline]] static bool Moves(const ModelT<P>& m, const P* held) {
    return m.disturbance.active && held != nullptr && m.disturbance.leader_noise > 0.0;
  }
};

/// The mean wind and Dryden turbulence through the drags (M54, M55): c (air − v) on each vehicle,
/// c_b (air − v_b) on the beam where the coupling has one. Held: the gust u, v, w (3) [m/s].
struct WindDrag : DisturbanceSeams {
  static constexpr std::string_view kName = "wind";
  static constexpr std::size_t kInputs = 3;

  /// `base` plus the drag c (air − v) of the vehicle with state block `vehicle`, into `out` [N].
  template <class T, class P>
  [[gnu::always_inline]] static const Wrench<T>* AddDrag(const P& drag, const T air[3],
                                                         const T* vehicle, const Wrench<T>* base,
                                                         Wrench<T>& out) {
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

  template <class Coupling, class T, class P>
  [[gnu::always_inline]] static void Wrenches(const ModelT<P>& m, const P* held, const T* leader,
                                              const T* follower, const T* beam, T* dbeam,
                                              const Wrench<T>*& on_leader,
                                              const Wrench<T>*& on_follower,
                                              WrenchSlot<T> (&store)[2]) {
    const DisturbanceModelT<P>& d = m.disturbance;
    if (!(d.active && d.wind)) return;
    T air[3];
    for (std::size_t i = 0; i < 3; ++i) {
      air[i] = T(d.wind_mean[i] + (held != nullptr ? held[i] : P(0.0)));
    }
    on_leader = AddDrag(d.drag, air, leader, on_leader, store[0].Make());
    on_follower = AddDrag(d.drag, air, follower, on_follower, store[1].Make());
    Coupling::AddPayloadDrag(m, d.beam_drag, air, beam, dbeam);
  }
};

/// The force sensor's bias and its held (white or first-order) noise (M53), on the world-frame
/// reading [N]. Held: the noise (3).
struct ForceSensorError : DisturbanceSeams {
  static constexpr std::string_view kName = "force_sensor";
  static constexpr std::size_t kInputs = 3;

  template <class T, class P>
  [[gnu::always_inline]] static void Measurement(const ModelT<P>& m, const P* held, T* force) {
    AddBiasAndNoise(m, m.disturbance.force_bias, held, force);
  }
};

/// The accelerometer's bias and white noise (M53), on v̇_F before the IMU filter [m/s²]. Held:
/// the noise (3).
struct AccelerometerError : DisturbanceSeams {
  static constexpr std::string_view kName = "accelerometer";
  static constexpr std::size_t kInputs = 3;

  template <class T, class P>
  [[gnu::always_inline]] static void Acceleration(const ModelT<P>& m, const P* held, T* acc) {
    AddBiasAndNoise(m, m.disturbance.accel_bias, held, acc);
  }
};

/// Every disturbance, in the order their held inputs are laid out (DisturbanceInputsT).
using Disturbances = PartList<ForceSensorError, AccelerometerError, LeaderPositionNoise, WindDrag>;

/// The offset of disturbance D's held inputs in DisturbanceInputsT::values.
template <class D, class List = Disturbances>
struct HeldOffset;
template <class D, class... Ds>
struct HeldOffset<D, PartList<Ds...>> {
  static constexpr std::size_t value = [] {
    constexpr bool same[] = {std::is_same_v<D, Ds>...};
    constexpr std::size_t sizes[] = {Ds::kInputs...};
    std::size_t offset = 0;
    for (std::size_t i = 0; i < sizeof...(Ds) && !same[i]; ++i) offset += sizes[i];
    return offset;
  }();
};

template <class... Ds>
constexpr std::size_t HeldSize(PartList<Ds...>) {
  return (Ds::kInputs + ... + 0);
}

static_assert(DisturbancePart<LeaderPositionNoise> && DisturbancePart<WindDrag> &&
              DisturbancePart<ForceSensorError> && DisturbancePart<AccelerometerError>);

}  // namespace tandemtune::dynamics

namespace tandemtune {

/// The values held over one output interval: each disturbance's block, at its HeldOffset; and a
/// logged manoeuvre's reference velocity over the interval (docs/model.md §3).
template <class P = double>
struct DisturbanceInputsT {
  static constexpr std::size_t kSize = dynamics::HeldSize(dynamics::Disturbances{});
  P values[kSize] = {};
  /// (r_d(t_{k+1}) − r_d(t_k)) / Δt_out over [t_k, t_{k+1}) of a logged manoeuvre [m/s].
  P reference_velocity[3] = {};
  /// Disturbance D's held values.
  template <class D>
  P* Of() {
    return values + dynamics::HeldOffset<D>::value;
  }
  template <class D>
  const P* Of() const {
    return values + dynamics::HeldOffset<D>::value;
  }
};
using DisturbanceInputs = DisturbanceInputsT<double>;

}  // namespace tandemtune
