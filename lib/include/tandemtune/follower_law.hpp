// How the follower flies: the follower-law part of the composed closed loop (closed_loop.hpp). From
// the measurement, the follower's own states and the law's states to an attitude command and the
// law's state derivatives.
#pragma once

#include <cstddef>

#include "tandemtune/model.hpp"
#include "tandemtune/sensor.hpp"

namespace tandemtune::dynamics {

/// The article's admittance law (docs/model.md §4, article eqs. 10–12, sign per §8): the contact
/// motion dead-reckoned from the force, the admittance force error e, its filtered derivative, and
/// the commands θ^d = P_x e_x + D_x ė_x, φ^d = −(P_y e_y + D_y ė_y), Δω_F = P_Z e_z + D_Z ė_z.
/// States: p_c [m], v_c [m/s], s [N] (the derivative filter).
struct AdmittanceLaw {
  static constexpr std::size_t kStates = 9;
  static constexpr std::size_t kContactPos = 0, kContactVel = 3, kFilter = 6;

  template <class T>
  static AttitudeCommand<T> Command(const Model& m, const Measurement<T>& y, const T* follower,
                                    const T* law, T* dlaw) {
    namespace vs = vehicle_state;
    const AdmittanceModel& a = m.admittance;
    const double mass = m.follower.trim_mass;
    T e[3], e_dot[3];
    for (int i = 0; i < 3; ++i) {
      // Contact acceleration and motion (eq. 17): v̇_c = a_c = F/m.
      const T a_c = y.force[i] / mass;
      dlaw[kContactPos + i] = law[kContactVel + i];
      dlaw[kContactVel + i] = a_c;
      // Admittance force error (eqs. 10–12) [N].
      e[i] = y.force[i] + a.virtual_mass[i] * (a_c - y.accel[i]) +
             a.damping[i] * (law[kContactVel + i] - follower[vs::kVel + i]) +
             a.stiffness[i] * (law[kContactPos + i] - follower[vs::kPos + i]);
      // Filtered derivative: ṡ = N (e − s), ė ≈ N (e − s) [N/s].
      e_dot[i] = a.derivative_filter_rate * (e[i] - law[kFilter + i]);
      dlaw[kFilter + i] = e_dot[i];
    }
    // Commands (eq. 12 with eq. 3's pairing: θ along x, φ along y).
    return {-(a.p_y * e[1] + a.d_y * e_dot[1]), a.p_x * e[0] + a.d_x * e_dot[0],
            a.p_z * e[2] + a.d_z * e_dot[2]};
  }
};

}  // namespace tandemtune::dynamics
