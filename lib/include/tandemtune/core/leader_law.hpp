// The leader: its reference (a target stepped at t = 0 and shaped per axis) and its outer PD loop
// (docs/model.md §3, article eqs. 2–4). A part of the composed closed loop (closed_loop.hpp).
#pragma once

#include <cstddef>

#include "tandemtune/core/model.hpp"

namespace tandemtune::dynamics {

/// The reference block: r_d [m] and ṙ_d [m/s].
namespace reference_state {
inline constexpr std::size_t kPos = 0, kVel = 3, kSize = 6;
}  // namespace reference_state

struct LeaderLaw {
  static constexpr std::size_t kStates = reference_state::kSize;  // its reference's
  /// The reference's derivatives into `dref` and the leader's attitude command. `logged`: a logged
  /// manoeuvre's reference velocity over the current interval (nullptr: at rest).
  template <class T, class P>
  static AttitudeCommand<T> Derivatives(const ModelT<P>& m, const T* ref, const T* leader, T* dref,
                                        const P* logged = nullptr) {
    namespace rs = reference_state;
    namespace vs = vehicle_state;
    // Shaping filter (docs/model.md §3): r̈_d = ω_n² (r_target − r_d) − 2 ζ ω_n ṙ_d.
    const P wn2 = m.reference.shaping_omega * m.reference.shaping_omega;
    const P damp = 2.0 * m.reference.shaping_zeta * m.reference.shaping_omega;
    const bool log = m.logged;
    T a_d[3];
    for (int i = 0; i < 3; ++i) {
      const T rd = ref[rs::kPos + i];
      T rd_dot = ref[rs::kVel + i];
      if (log) {
        // A logged manoeuvre (docs/model.md §3): r_d moves at the interval's held slope, so that
        // it is the log's reference at every output sample and linear between them; ṙ_d is that
        // slope. The velocity state stays 0.
        rd_dot = T(logged != nullptr ? logged[i] : P(0.0));
        dref[rs::kPos + i] = rd_dot;
        dref[rs::kVel + i] = T(0.0);
      } else {
        dref[rs::kPos + i] = rd_dot;
        dref[rs::kVel + i] = wn2 * (m.reference.target[i] - rd) - damp * rd_dot;
      }
      // Outer PD (eq. 2) [m/s²].
      a_d[i] = m.leader_law.kp[i] * (rd - leader[vs::kPos + i]) +
               m.leader_law.kd[i] * (rd_dot - leader[vs::kVel + i]);
    }
    return Attitude(m, m.leader, a_d);
  }

  /// Attitude setpoints (eq. 3, ψ_T = 0) and collective (eq. 4) [rad, rpm] of vehicle v for the
  /// desired acceleration a_d [m/s²].
  template <class T, class P>
  static AttitudeCommand<T> Attitude(const ModelT<P>& m, const VehicleModelT<P>& v,
                                     const T a_d[3]) {
    const P g = m.gravity;
    return {-a_d[1] / g, a_d[0] / g,
            v.trim_mass * a_d[2] / (8.0 * v.design_thrust_constant * v.hover_speed)};
  }
};

}  // namespace tandemtune::dynamics
