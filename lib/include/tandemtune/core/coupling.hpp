// How the two vehicles interact: the coupling part of the composed closed loop (closed_loop.hpp).
// A coupling may have states of its own (a beam), applies a wrench to each vehicle, and produces
// the true quantities the follower's sensor reads.
#pragma once

#include <cstddef>
#include <vector>

#include "tandemtune/core/model.hpp"
#include "tandemtune/core/parts.hpp"
#include "tandemtune/core/run_status.hpp"
#include "tandemtune/core/sensor.hpp"
#include "tandemtune/core/state_layout.hpp"

namespace tandemtune::dynamics {

/// The paper coupling (docs/model.md §4): the vehicles never touch; the follower's force sensor is
/// handed the leader's net force on its share, F = R(η_L)·e3·u4,L − m g e3 = m·v̇_L (article eq. 16,
/// full rotation).
struct PaperCoupling {
  static constexpr std::string_view kName = "paper";
  static constexpr std::size_t kStates = 0;
  static constexpr bool kHasBeam = false;
  static constexpr bool kStiff = false;
  /// The follower reads the force exactly and filters its IMU, whatever its law.
  template <class Law>
  using SensorFor = ForceImuSensor;

  /// What the coupling does to the vehicles before their dynamics: nothing here.
  template <class T>
  struct Interaction {
    static constexpr const Wrench<T>* Leader() { return nullptr; }
    static constexpr const Wrench<T>* Follower() { return nullptr; }
  };
  template <class T, class P>
  static Interaction<T> Interact(const ModelT<P>&, const T* /*leader*/, const T* /*follower*/,
                                 const T* /*own*/, T* /*down*/, const EulerTrig<T>&,
                                 const EulerTrig<T>&) {
    return {};
  }

  /// The force the follower's sensor reads, from the leader's acceleration [N].
  template <class T, class P>
  static CouplingReading<T> Sense(const ModelT<P>& m, const Interaction<T>&, const T* /*down*/,
                                  const T leader_acc[3]) {
    CouplingReading<T> y;
    for (int i = 0; i < 3; ++i) {
      y.force[i] = m.leader.mass * leader_acc[i];
      y.direction[i] = T(i == 0 ? 1.0 : 0.0);
      y.direction_rate[i] = T(0.0);
      y.direction_acc[i] = T(0.0);
    }
    return y;
  }

  /// The wind's drag on the payload (docs/model.md §11): the paper's payload is no body of its own.
  template <class T, class P>
  static void AddPayloadDrag(const ModelT<P>&, const P&, const T*, const T*, T*) {}

  /// The tilt of the line from the follower to the leader from the horizontal (the paper's beam
  /// joins the two vehicles) [rad].
  static double Tilt(const Model&, const double* leader, const double* follower, const double*) {
    namespace vs = vehicle_state;
    const double dx = leader[vs::kPos] - follower[vs::kPos];
    const double dy = leader[vs::kPos + 1] - follower[vs::kPos + 1];
    const double dz = leader[vs::kPos + 2] - follower[vs::kPos + 2];
    return std::atan2(dz, std::hypot(dx, dy));
  }

  /// Its initial state: none.
  static void Initialize(const Model&, double*) {}
  /// Signals of its own for the time series (closed_loop.hpp): none.
  static void AddSignals(std::vector<SignalInfo>&) {}
  static void WriteSignals(const Model&, const double*, const Interaction<double>&, double*) {}
  /// Its own divergence rules: none (docs/model.md §5 holds for the vehicles).
  static Departure Divergence(const Model&, const double*, const double*, const double*) {
    return {};
  }
};

}  // namespace tandemtune::dynamics
