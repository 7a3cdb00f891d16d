// How the two vehicles interact: the coupling part of the composed closed loop (closed_loop.hpp).
// A coupling may have states of its own (a beam), applies a wrench to each vehicle, and produces
// the true quantities the follower's sensor reads.
#pragma once

#include <cstddef>

#include "tandemtune/model.hpp"

namespace tandemtune::dynamics {

/// The paper coupling (docs/model.md §4): the vehicles never touch; the follower's force sensor is
/// handed the leader's net force on its share, F = R(η_L)·e3·u4,L − m g e3 = m·v̇_L (article eq. 16,
/// full rotation).
struct PaperCoupling {
  static constexpr std::size_t kStates = 0;

  /// What the coupling does to the vehicles before their dynamics: nothing here.
  template <class T>
  struct Interaction {
    static constexpr const Wrench<T>* leader = nullptr;
    static constexpr const Wrench<T>* follower = nullptr;
  };
  template <class T>
  static Interaction<T> Interact(const Model&, const T* /*x*/, T* /*dcoupling*/) {
    return {};
  }

  /// The force the follower's sensor reads, from the leader's acceleration [N].
  template <class T>
  static void SensedForce(const Model& m, const T* /*x*/, const T leader_acc[3], T force[3]) {
    for (int i = 0; i < 3; ++i) force[i] = m.leader.mass * leader_acc[i];
  }
};

}  // namespace tandemtune::dynamics
