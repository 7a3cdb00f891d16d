// One quadrotor with its inner attitude loop (docs/model.md §2): its constants, its 16-state block
// and its right-hand side, which takes the attitude command of whatever flies it (leader law,
// follower law) and, where a coupling attaches something to it, an external wrench. Templated on
// the scalar type (double, an AD type, later a SIMD batch); no allocation, no I/O, no throws.
#pragma once

#include <cmath>
#include <cstddef>

#include "tandemtune/core/lanes.hpp"
#include "tandemtune/core/scenario.hpp"

namespace tandemtune {

/// The constants of one vehicle (docs/model.md §2).
template <class P = double>
struct VehicleModelT {
  P mass = 0.0;             ///< the mass this vehicle's body accelerates [kg]
  P hover_speed = 0.0;      ///< ω_h = √(m g / (4 kF)), m the mass it carries at trim [rpm]
  P trim_mass = 0.0;        ///< m = mQ + mP/2, the mass it holds up at hover [kg]
  P thrust_constant = 0.0;  ///< kF, the plant's [N/rpm²]
  /// kF as the controller was designed with: the plant's unless a Monte Carlo sample perturbs it
  /// (docs/robust.md) [N/rpm²]
  P design_thrust_constant = 0.0;
  P drag_constant = 0.0;  ///< kM [N·m/rpm²]
  P arm_length = 0.0;     ///< l [m]
  AxesOf<P> inertia{};    ///< Ixx, Iyy, Izz [kg·m²]
  P rotor_rate = 0.0;     ///< 1/τ_m [1/s]
  /// The mixer saturates its commands to [rotor_min, rotor_max]; without bounds it still floors
  /// them at 0: a rotor never turns backwards (docs/model.md §10).
  bool rotor_limits = false;
  P rotor_min = 0.0, rotor_max = 0.0;  ///< [rpm]
  // Inner attitude PD (article eq. 6), [rpm/rad] and [rpm·s/rad].
  P kp_roll = 0.0, kd_roll = 0.0;
  P kp_pitch = 0.0, kd_pitch = 0.0;
  P kp_yaw = 0.0, kd_yaw = 0.0;
};
using VehicleModel = VehicleModelT<double>;

/// Calls f(from.x, to.x) for every parameter of a vehicle (model.hpp's ForEachParameter).
template <class A, class B, class F>
void ForEachParameter(const VehicleModelT<A>& from, VehicleModelT<B>& to, F&& f) {
  f(from.mass, to.mass), f(from.hover_speed, to.hover_speed), f(from.trim_mass, to.trim_mass);
  f(from.thrust_constant, to.thrust_constant);
  f(from.design_thrust_constant, to.design_thrust_constant);
  f(from.drag_constant, to.drag_constant), f(from.arm_length, to.arm_length);
  for (int i = 0; i < 3; ++i) f(from.inertia[i], to.inertia[i]);
  f(from.rotor_rate, to.rotor_rate), f(from.rotor_min, to.rotor_min);
  f(from.rotor_max, to.rotor_max);
  f(from.kp_roll, to.kp_roll), f(from.kd_roll, to.kd_roll), f(from.kp_pitch, to.kp_pitch);
  f(from.kd_pitch, to.kd_pitch), f(from.kp_yaw, to.kp_yaw), f(from.kd_yaw, to.kd_yaw);
}
/// The vehicle's structure: whether its rotors are bounded.
inline bool SameStructure(const VehicleModel& a, const VehicleModel& b) {
  return a.rotor_limits == b.rotor_limits;
}
template <class A, class B>
void CopyStructure(const VehicleModelT<A>& from, VehicleModelT<B>& to) {
  to.rotor_limits = from.rotor_limits;
}
// A member added above goes into one of the walks; the size reminds whoever adds one.
static_assert(sizeof(VehicleModel) == 160, "a vehicle member was added: walk it above");

/// The offsets inside one vehicle's block: position p, velocity v [m, m/s], Euler angles
/// η = (φ, θ, ψ) [rad], body rates ω = (p, q, r) [rad/s], rotor speeds ω_1..4 [rpm].
namespace vehicle_state {
inline constexpr std::size_t kPos = 0, kVel = 3, kEuler = 6, kRate = 9, kRotor = 12;
inline constexpr std::size_t kSize = 16;
}  // namespace vehicle_state

namespace dynamics {

/// What the outer loop asks of a vehicle: attitude setpoints φ^d, θ^d [rad] (ψ^d = 0) and the
/// collective rotor-speed increment Δω_F [rpm].
template <class T>
struct AttitudeCommand {
  T roll;
  T pitch;
  T collective;
};

/// A wrench applied to a vehicle from outside (a grip): a force in the world frame [N] and a torque
/// in the vehicle's body frame [N·m].
template <class T>
struct Wrench {
  T force[3];
  T torque[3];
};

/// sin and cos of one vehicle's Euler angles, computed once per evaluation.
template <class T>
struct EulerTrig {
  T sphi, cphi, stheta, ctheta, spsi, cpsi;
  explicit EulerTrig(const T* x) {
    T s[3], c[3];
    lanes::SinCosEach<3>(x + vehicle_state::kEuler, s, c);
    sphi = s[0], stheta = s[1], spsi = s[2];
    cphi = c[0], ctheta = c[1], cpsi = c[2];
  }
};

/// ω² of a rotor speed ω, from its non-negative part: a rotor that a numerical step took below 0
/// makes no thrust and no torque (docs/model.md §10) [rpm²].
template <class T>
inline T SpeedSquared(const T& w) {
  const T positive = lanes::RaiseTo(w, T(0.0));
  return positive * positive;
}

/// Thrust u4 = Σ kF ω_i² [N] and the resulting acceleration R(η)·e3·u4/m − g e3 [m/s²] of one
/// vehicle, from its state block (docs/model.md §2, article eqs. 8–9), plus F/m of an external
/// wrench when there is one (a grip, docs/model.md §9). Depends on the state only.
template <class T, class P>
inline T ThrustAcceleration(const VehicleModelT<P>& v, const P& g, const T* x,
                            const EulerTrig<T>& e, T acc[3], const Wrench<T>* external = nullptr) {
  namespace vs = vehicle_state;
  const T* w = x + vs::kRotor;
  const T thrust = v.thrust_constant * (SpeedSquared(w[0]) + SpeedSquared(w[1]) +
                                        SpeedSquared(w[2]) + SpeedSquared(w[3]));
  const T per_mass = thrust / v.mass;
  // R·e3 = (cφ sθ cψ + sφ sψ, cφ sθ sψ − sφ cψ, cφ cθ)  (docs/model.md §1)
  acc[0] = (e.cphi * e.stheta * e.cpsi + e.sphi * e.spsi) * per_mass;
  acc[1] = (e.cphi * e.stheta * e.spsi - e.sphi * e.cpsi) * per_mass;
  acc[2] = e.cphi * e.ctheta * per_mass - g;
  if (external != nullptr) {
    for (int i = 0; i < 3; ++i) acc[i] += external->force[i] / v.mass;
  }
  return thrust;
}

template <class T, class P>
inline T ThrustAcceleration(const VehicleModelT<P>& v, const P& g, const T* x, T acc[3],
                            const Wrench<T>* external = nullptr) {
  return ThrustAcceleration(v, g, x, EulerTrig<T>(x), acc, external);
}

/// Derivative of one vehicle's 16-state block (docs/model.md §2): kinematics, the inner attitude
/// PD (article eq. 6), the mixer (eq. 7, corrected), rotor lag, forces and torques (eqs. 8–9),
/// rigid-body dynamics with the optional external wrench. `acc` receives v̇ [m/s²].
/// `trig` is EulerTrig(x), computed once per evaluation for the coupling and the vehicle.
template <class T, class P>
inline void VehicleDerivatives(const VehicleModelT<P>& v, const P& g, const T* x,
                               const EulerTrig<T>& trig, const AttitudeCommand<T>& cmd,
                               const Wrench<T>* external, T* dx, T acc[3]) {
  namespace vs = vehicle_state;
  const T phi = x[vs::kEuler + 0], theta = x[vs::kEuler + 1];
  const T p = x[vs::kRate + 0], q = x[vs::kRate + 1], r = x[vs::kRate + 2];
  const T sphi = trig.sphi, cphi = trig.cphi, ctheta = trig.ctheta;
  const T ttheta = trig.stheta / ctheta;

  // Euler-angle rates η̇ = W(η) ω (docs/model.md §1) [rad/s].
  const T phi_dot = p + sphi * ttheta * q + cphi * ttheta * r;
  const T theta_dot = cphi * q - sphi * r;
  const T psi_dot = (sphi * q + cphi * r) / ctheta;

  // Inner loop (eq. 6), derivative on the measured rate, ψ^d = 0 [rpm].
  const T d_roll = v.kp_roll * (cmd.roll - phi) - v.kd_roll * phi_dot;
  const T d_pitch = v.kp_pitch * (cmd.pitch - theta) - v.kd_pitch * theta_dot;
  const T d_yaw = v.kp_yaw * (T(0) - x[vs::kEuler + 2]) - v.kd_yaw * psi_dot;

  // Mixer (eq. 7 as corrected in docs/model.md §2) and first-order rotor lag [rpm/s].
  const T base = v.hover_speed + cmd.collective;
  T command[4] = {base - d_pitch + d_yaw, base + d_roll - d_yaw, base + d_pitch + d_yaw,
                  base - d_roll - d_yaw};
  if (v.rotor_limits) {  // docs/model.md §10: each command saturated to the rotor's range
    for (T& c : command) {
      c = lanes::LowerTo(lanes::RaiseTo(c, T(v.rotor_min)), T(v.rotor_max));
    }
  } else {  // no bounds, but no rotor is commanded to turn backwards
    for (T& c : command) c = lanes::RaiseTo(c, T(0.0));
  }
  const T* w = x + vs::kRotor;
  for (int i = 0; i < 4; ++i) dx[vs::kRotor + i] = (command[i] - w[i]) * v.rotor_rate;

  // Rotor forces and torques from the actual speeds (eqs. 8–9, signs per docs/model.md §2).
  // A rotor that a numerical step took below 0 makes no thrust and no torque (docs/model.md §10).
  const T wp[4] = {lanes::RaiseTo(w[0], T(0.0)), lanes::RaiseTo(w[1], T(0.0)),
                   lanes::RaiseTo(w[2], T(0.0)), lanes::RaiseTo(w[3], T(0.0))};
  const T f[4] = {v.thrust_constant * wp[0] * wp[0], v.thrust_constant * wp[1] * wp[1],
                  v.thrust_constant * wp[2] * wp[2], v.thrust_constant * wp[3] * wp[3]};
  T u1 = v.arm_length * (f[1] - f[3]);
  T u2 = v.arm_length * (f[2] - f[0]);
  T u3 = v.drag_constant * (wp[0] * wp[0] - wp[1] * wp[1] + wp[2] * wp[2] - wp[3] * wp[3]);

  // Translation: ṗ = v, m v̇ = R e3 u4 − m g e3 (+ F).
  ThrustAcceleration(v, g, x, trig, acc, external);
  if (external != nullptr) {
    u1 += external->torque[0];
    u2 += external->torque[1];
    u3 += external->torque[2];
  }
  for (int i = 0; i < 3; ++i) {
    dx[vs::kPos + i] = x[vs::kVel + i];
    dx[vs::kVel + i] = acc[i];
  }
  dx[vs::kEuler + 0] = phi_dot;
  dx[vs::kEuler + 1] = theta_dot;
  dx[vs::kEuler + 2] = psi_dot;

  // Rotation: I ω̇ = u − ω × (I ω) (+ T).
  const P ixx = v.inertia[0], iyy = v.inertia[1], izz = v.inertia[2];
  dx[vs::kRate + 0] = (u1 - (izz - iyy) * q * r) / ixx;
  dx[vs::kRate + 1] = (u2 - (ixx - izz) * r * p) / iyy;
  dx[vs::kRate + 2] = (u3 - (iyy - ixx) * p * q) / izz;
}

}  // namespace dynamics
}  // namespace tandemtune
