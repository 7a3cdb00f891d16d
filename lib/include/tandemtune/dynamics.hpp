// The right-hand side of the closed loop (docs/model.md §2–§4), templated on the scalar type so
// that later SIMD batches or automatic differentiation reuse the one model. No allocation, no I/O,
// no throws.
#pragma once

#include <cmath>

#include "tandemtune/model.hpp"

namespace tandemtune::dynamics {

/// What the outer loop asks of a vehicle: attitude setpoints φ^d, θ^d [rad] (ψ^d = 0) and the
/// collective rotor-speed increment Δω_F [rpm].
template <class T>
struct AttitudeCommand {
  T roll;
  T pitch;
  T collective;
};

/// sin and cos of one vehicle's Euler angles, computed once per evaluation (no repeated
/// trigonometry per stage).
template <class T>
struct EulerTrig {
  T sphi, cphi, stheta, ctheta, spsi, cpsi;
  explicit EulerTrig(const T* x) {
    using std::cos;
    using std::sin;
    namespace ps = paper_state;
    sphi = sin(x[ps::kEuler + 0]);
    cphi = cos(x[ps::kEuler + 0]);
    stheta = sin(x[ps::kEuler + 1]);
    ctheta = cos(x[ps::kEuler + 1]);
    spsi = sin(x[ps::kEuler + 2]);
    cpsi = cos(x[ps::kEuler + 2]);
  }
};

/// Thrust u4 = Σ kF ω_i² [N] and the resulting acceleration R(η)·e3·u4/m − g e3 [m/s²] of one
/// vehicle, from its state block (docs/model.md §2, eqs. 8–9). Depends on the state only.
template <class T>
inline T ThrustAcceleration(const VehicleModel& v, double g, const T* x, const EulerTrig<T>& e,
                            T acc[3]) {
  namespace ps = paper_state;
  const T* w = x + ps::kRotor;
  const T thrust = v.thrust_constant * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2] + w[3] * w[3]);
  const T per_mass = thrust / v.mass;
  // R·e3 = (cφ sθ cψ + sφ sψ, cφ sθ sψ − sφ cψ, cφ cθ)  (docs/model.md §1)
  acc[0] = (e.cphi * e.stheta * e.cpsi + e.sphi * e.spsi) * per_mass;
  acc[1] = (e.cphi * e.stheta * e.spsi - e.sphi * e.cpsi) * per_mass;
  acc[2] = e.cphi * e.ctheta * per_mass - g;
  return thrust;
}

template <class T>
inline T ThrustAcceleration(const VehicleModel& v, double g, const T* x, T acc[3]) {
  return ThrustAcceleration(v, g, x, EulerTrig<T>(x), acc);
}

/// Derivative of one vehicle's 16-state block (docs/model.md §2): kinematics, the inner attitude PD
/// (eq. 6), the mixer (eq. 7, corrected), rotor lag, forces and torques (eqs. 8–9), rigid-body
/// dynamics. `acc` receives v̇ [m/s²].
template <class T>
inline void VehicleDerivatives(const VehicleModel& v, double g, const T* x,
                               const AttitudeCommand<T>& cmd, T* dx, T acc[3]) {
  namespace ps = paper_state;
  const EulerTrig<T> trig(x);
  const T phi = x[ps::kEuler + 0], theta = x[ps::kEuler + 1];
  const T p = x[ps::kRate + 0], q = x[ps::kRate + 1], r = x[ps::kRate + 2];
  const T sphi = trig.sphi, cphi = trig.cphi, ctheta = trig.ctheta;
  const T ttheta = trig.stheta / ctheta;

  // Euler-angle rates η̇ = W(η) ω (docs/model.md §1) [rad/s].
  const T phi_dot = p + sphi * ttheta * q + cphi * ttheta * r;
  const T theta_dot = cphi * q - sphi * r;
  const T psi_dot = (sphi * q + cphi * r) / ctheta;

  // Inner loop (eq. 6), derivative on the measured rate, ψ^d = 0 [rpm].
  const T d_roll = v.kp_roll * (cmd.roll - phi) - v.kd_roll * phi_dot;
  const T d_pitch = v.kp_pitch * (cmd.pitch - theta) - v.kd_pitch * theta_dot;
  const T d_yaw = v.kp_yaw * (T(0) - x[ps::kEuler + 2]) - v.kd_yaw * psi_dot;

  // Mixer (eq. 7 as corrected in docs/model.md §2) and first-order rotor lag [rpm/s].
  const T base = v.hover_speed + cmd.collective;
  const T command[4] = {base - d_pitch + d_yaw, base + d_roll - d_yaw, base + d_pitch + d_yaw,
                        base - d_roll - d_yaw};
  const T* w = x + ps::kRotor;
  for (int i = 0; i < 4; ++i) dx[ps::kRotor + i] = (command[i] - w[i]) * v.rotor_rate;

  // Rotor forces and torques from the actual speeds (eqs. 8–9, signs per docs/model.md §2).
  const T f[4] = {v.thrust_constant * w[0] * w[0], v.thrust_constant * w[1] * w[1],
                  v.thrust_constant * w[2] * w[2], v.thrust_constant * w[3] * w[3]};
  const T u1 = v.arm_length * (f[1] - f[3]);
  const T u2 = v.arm_length * (f[2] - f[0]);
  const T u3 = v.drag_constant * (w[0] * w[0] - w[1] * w[1] + w[2] * w[2] - w[3] * w[3]);

  // Translation: ṗ = v, m v̇ = R e3 u4 − m g e3.
  ThrustAcceleration(v, g, x, trig, acc);
  for (int i = 0; i < 3; ++i) {
    dx[ps::kPos + i] = x[ps::kVel + i];
    dx[ps::kVel + i] = acc[i];
  }
  dx[ps::kEuler + 0] = phi_dot;
  dx[ps::kEuler + 1] = theta_dot;
  dx[ps::kEuler + 2] = psi_dot;

  // Rotation: I ω̇ = u − ω × (I ω).
  const double ixx = v.inertia[0], iyy = v.inertia[1], izz = v.inertia[2];
  dx[ps::kRate + 0] = (u1 - (izz - iyy) * q * r) / ixx;
  dx[ps::kRate + 1] = (u2 - (ixx - izz) * r * p) / iyy;
  dx[ps::kRate + 2] = (u3 - (iyy - ixx) * p * q) / izz;
}

/// Contact force F = R(η_L)·e3·u4,L − m g e3 [N] (eq. 16, full rotation): the leader's net force on
/// its share, which the follower's sensor measures in the paper coupling (docs/model.md §4).
template <class T>
inline void ContactForce(const Model& m, const T* x, T force[3]) {
  T acc[3];
  ThrustAcceleration(m.leader, m.gravity, x + paper_state::kLeader, acc);
  for (int i = 0; i < 3; ++i) force[i] = m.leader.mass * acc[i];
}

/// ẋ = f(x) of the paper coupling (docs/model.md §3–§4); autonomous, 50 states (model.hpp).
template <class T>
inline void PaperDerivatives(const Model& m, const T* x, T* dx) {
  namespace ps = paper_state;
  const T* leader = x + ps::kLeader;
  const T* follower = x + ps::kFollower;
  const double g = m.gravity;

  // Shaping filter (docs/model.md §3): r̈_d = ω_n² (r_target − r_d) − 2 ζ ω_n ṙ_d.
  const double wn2 = m.shaping_omega * m.shaping_omega;
  const double damp = 2.0 * m.shaping_zeta * m.shaping_omega;
  T a_d[3];
  for (int i = 0; i < 3; ++i) {
    const T rd = x[ps::kShapedPos + i], rd_dot = x[ps::kShapedVel + i];
    dx[ps::kShapedPos + i] = rd_dot;
    dx[ps::kShapedVel + i] = wn2 * (m.target[i] - rd) - damp * rd_dot;
    // Leader outer PD (eq. 2) [m/s²].
    a_d[i] = m.leader_kp[i] * (rd - leader[ps::kPos + i]) +
             m.leader_kd[i] * (rd_dot - leader[ps::kVel + i]);
  }
  // Attitude setpoints (eq. 3, ψ_T = 0) and collective (eq. 4).
  const AttitudeCommand<T> leader_cmd{
      -a_d[1] / g, a_d[0] / g,
      m.leader.mass * a_d[2] / (8.0 * m.leader.thrust_constant * m.leader.hover_speed)};
  T leader_acc[3];
  VehicleDerivatives(m.leader, g, leader, leader_cmd, dx + ps::kLeader, leader_acc);

  // Contact force (eq. 16): F = m·v̇_L, the same expression as ContactForce(); contact motion
  // (eq. 17): v̇_c = a_c = F/m.
  T force[3];
  for (int i = 0; i < 3; ++i) force[i] = m.leader.mass * leader_acc[i];
  const double mass = m.follower.mass;
  T e[3], e_dot[3];
  for (int i = 0; i < 3; ++i) {
    const T a_c = force[i] / mass;
    dx[ps::kContactPos + i] = x[ps::kContactVel + i];
    dx[ps::kContactVel + i] = a_c;
    // Admittance force error (eqs. 10–12, sign per docs/model.md §8) [N].
    e[i] = force[i] + m.virtual_mass[i] * (a_c - x[ps::kFollowerAccel + i]) +
           m.damping[i] * (x[ps::kContactVel + i] - follower[ps::kVel + i]) +
           m.stiffness[i] * (x[ps::kContactPos + i] - follower[ps::kPos + i]);
    // Filtered derivative: ṡ = N (e − s), ė ≈ N (e − s) [N/s].
    e_dot[i] = m.derivative_filter_rate * (e[i] - x[ps::kForceErrorFilter + i]);
    dx[ps::kForceErrorFilter + i] = e_dot[i];
  }
  // Follower commands (eq. 12, docs/model.md §4 pairing: θ along x, φ along y).
  const AttitudeCommand<T> follower_cmd{-(m.p_y * e[1] + m.d_y * e_dot[1]),
                                        m.p_x * e[0] + m.d_x * e_dot[0],
                                        m.p_z * e[2] + m.d_z * e_dot[2]};
  T follower_acc[3];
  VehicleDerivatives(m.follower, g, follower, follower_cmd, dx + ps::kFollower, follower_acc);
  // IMU acceleration filter: dâ_F/dt = N_a (v̇_F − â_F).
  for (int i = 0; i < 3; ++i) {
    dx[ps::kFollowerAccel + i] =
        m.accel_filter_rate * (follower_acc[i] - x[ps::kFollowerAccel + i]);
  }
}

}  // namespace tandemtune::dynamics
