// The physical coupling (docs/model.md §9): a rigid beam, a body of its own, held at its two ends
// by spring–damper grips at the vehicles' centres of mass. A coupling part of the composed closed
// loop (closed_loop.hpp), beside PaperCoupling (coupling.hpp). Templated on the scalar type; no
// allocation, no I/O, no throws.
#pragma once

#include <cmath>
#include <cstddef>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "tandemtune/core/coupling.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/state_layout.hpp"
#include "tandemtune/core/vehicle.hpp"

namespace tandemtune::dynamics {

/// The beam's block: position p_b [m], velocity v_b [m/s], orientation as a quaternion
/// q = (w, x, y, z) (used normalised; its norm is a neutral direction), body angular velocity ω_b
/// [rad/s]. The body x axis runs from the follower's end to the leader's.
namespace beam_state {
inline constexpr std::size_t kPos = 0, kVel = 3, kQuat = 6, kRate = 10, kSize = 13;
}  // namespace beam_state

/// 3×3 rotation matrices, row-major, and the little vector algebra the coupling needs.
template <class T>
struct Mat3 {
  T m[3][3];
  void Apply(const T v[3], T out[3]) const {  // out = M v
    for (int i = 0; i < 3; ++i) out[i] = m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2];
  }
  void ApplyTransposed(const T v[3], T out[3]) const {  // out = Mᵀ v
    for (int i = 0; i < 3; ++i) out[i] = m[0][i] * v[0] + m[1][i] * v[1] + m[2][i] * v[2];
  }
};

template <class T>
inline void Cross(const T a[3], const T b[3], T out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

/// R(q) of a quaternion q = (w, x, y, z), normalised here.
template <class T>
inline Mat3<T> QuaternionRotation(const T* q) {
  using std::sqrt;
  const T norm = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  const T w = q[0] / norm, x = q[1] / norm, y = q[2] / norm, z = q[3] / norm;
  Mat3<T> r;
  r.m[0][0] = T(1) - T(2) * (y * y + z * z);
  r.m[0][1] = T(2) * (x * y - w * z);
  r.m[0][2] = T(2) * (x * z + w * y);
  r.m[1][0] = T(2) * (x * y + w * z);
  r.m[1][1] = T(1) - T(2) * (x * x + z * z);
  r.m[1][2] = T(2) * (y * z - w * x);
  r.m[2][0] = T(2) * (x * z - w * y);
  r.m[2][1] = T(2) * (y * z + w * x);
  r.m[2][2] = T(1) - T(2) * (x * x + y * y);
  return r;
}

/// R(η) = Rz(ψ) Ry(θ) Rx(φ) of a vehicle's Euler angles (docs/model.md §1).
template <class T>
inline Mat3<T> EulerRotation(const EulerTrig<T>& e) {
  Mat3<T> r;
  r.m[0][0] = e.ctheta * e.cpsi;
  r.m[0][1] = e.sphi * e.stheta * e.cpsi - e.cphi * e.spsi;
  r.m[0][2] = e.cphi * e.stheta * e.cpsi + e.sphi * e.spsi;
  r.m[1][0] = e.ctheta * e.spsi;
  r.m[1][1] = e.sphi * e.stheta * e.spsi + e.cphi * e.cpsi;
  r.m[1][2] = e.cphi * e.stheta * e.spsi - e.sphi * e.cpsi;
  r.m[2][0] = -e.stheta;
  r.m[2][1] = e.sphi * e.ctheta;
  r.m[2][2] = e.cphi * e.ctheta;
  return r;
}

/// The physical coupling (docs/model.md §9). Grip i ∈ {L, F} joins vehicle i's centre p_i to beam
/// end e_i = p_b ± (L_b/2) d, d = R_b e1:
///   F_i = k_g (e_i − p_i) + c_g (ė_i − v_i)                      on vehicle i, −F_i on the beam;
///   pin:   T_i = c_t ((ω_b − ω_i)·d) d                               (world frame, on vehicle i);
///   rigid: T_i = (k_r/2) vee(R_b R_iᵀ − R_i R_bᵀ) + c_r (ω_b − ω_i),
/// the rigid grip's moment being the gradient of the potential k_r (1 − cos ϑ), ϑ the angle of the
/// vehicle's attitude relative to the beam's (measured from the initial relative attitude, the
/// identity: both start level along x), so that it equals k_r ϑ to second order and conserves
/// energy exactly. The beam: m_P v̇_b = −F_L − F_F − m_P g e3,
/// I_b ω̇_b = R_bᵀ Σ_i (r_i × (−F_i) − T_i) − ω_b × I_b ω_b.
struct PhysicalCoupling {
  static constexpr std::string_view kName = "physical";
  static constexpr std::size_t kStates = beam_state::kSize;
  static constexpr bool kHasBeam = true;
  static constexpr bool kStiff = true;  // the grips' fast modes
  /// The grip sensor; with the far end's filter only for a law that reads it (unread, its fast
  /// states would still set the stiff integrator's steps).
  template <class Law>
  using SensorFor = std::conditional_t<Law::kReadsFarEnd, FarEndGripSensor, GripSensor>;

  template <class T>
  struct Interaction {
    Wrench<T> wrench[2];  ///< on the leader, on the follower
    Mat3<T> rotation;     ///< R_b
    T direction[3];       ///< d = R_b e1, the beam's axis in the world frame
    T omega[3];           ///< ω_b in the world frame [rad/s]
    const Wrench<T>* Leader() const { return &wrench[0]; }
    const Wrench<T>* Follower() const { return &wrench[1]; }
  };

  /// Grip k's end relative to the beam's centre, r_k = ±(L_b/2) d (leader +, follower −) [m], and
  /// its stretch e_k − p_k from the vehicle's centre [m].
  template <class T, class P>
  static void GripGeometry(const BeamModelT<P>& b, int k, const T* beam, const T direction[3],
                           const T* vehicle, T r[3], T stretch[3]) {
    const P side = k == 0 ? b.half_length : -b.half_length;
    for (int i = 0; i < 3; ++i) {
      r[i] = side * direction[i];
      stretch[i] = beam[beam_state::kPos + i] + r[i] - vehicle[vehicle_state::kPos + i];
    }
  }

  template <class T, class P>
  static Interaction<T> Interact(const ModelT<P>& m, const T* leader, const T* follower,
                                 const T* beam, T* dbeam, const EulerTrig<T>& leader_trig,
                                 const EulerTrig<T>& follower_trig) {
    namespace bs = beam_state;
    namespace vs = vehicle_state;
    const BeamModelT<P>& b = m.beam;
    Interaction<T> out;
    out.rotation = QuaternionRotation(beam + bs::kQuat);
    const Mat3<T>& rb = out.rotation;
    T omega_body[3] = {beam[bs::kRate], beam[bs::kRate + 1], beam[bs::kRate + 2]};
    rb.Apply(omega_body, out.omega);
    for (int i = 0; i < 3; ++i) out.direction[i] = rb.m[i][0];
    T force_on_beam[3] = {T(0), T(0), T(-b.mass * m.gravity)};
    T torque_on_beam[3] = {T(0), T(0), T(0)};  // world frame, about p_b
    for (int k = 0; k < 2; ++k) {
      const T* v = k == 0 ? leader : follower;
      T r[3], stretch[3], omega_cross_r[3];
      GripGeometry(b, k, beam, out.direction, v, r, stretch);
      Cross(out.omega, r, omega_cross_r);
      Wrench<T>& w = out.wrench[k];
      for (int i = 0; i < 3; ++i) {
        const T end_vel = beam[bs::kVel + i] + omega_cross_r[i];
        w.force[i] = b.stiffness * stretch[i] + b.damping * (end_vel - v[vs::kVel + i]);
        force_on_beam[i] -= w.force[i];
      }
      T minus_f[3] = {-w.force[0], -w.force[1], -w.force[2]}, moment[3];
      Cross(r, minus_f, moment);
      // The vehicle's attitude and world angular velocity.
      const Mat3<T> ri = EulerRotation(k == 0 ? leader_trig : follower_trig);
      T rate_body[3] = {v[vs::kRate], v[vs::kRate + 1], v[vs::kRate + 2]}, rate[3];
      ri.Apply(rate_body, rate);
      T tw[3];  // T_k in the world frame
      if (b.rigid) {
        // vee(A − Aᵀ)/2 of A = R_b R_iᵀ: A_jl = Σ_c R_b[j][c] R_i[l][c].
        auto a = [&](int j, int l) {
          return rb.m[j][0] * ri.m[l][0] + rb.m[j][1] * ri.m[l][1] + rb.m[j][2] * ri.m[l][2];
        };
        const T skew[3] = {T(0.5) * (a(2, 1) - a(1, 2)), T(0.5) * (a(0, 2) - a(2, 0)),
                           T(0.5) * (a(1, 0) - a(0, 1))};
        for (int i = 0; i < 3; ++i) {
          tw[i] = b.rot_stiffness * skew[i] + b.rot_damping * (out.omega[i] - rate[i]);
        }
      } else {
        const T spin = (out.omega[0] - rate[0]) * out.direction[0] +
                       (out.omega[1] - rate[1]) * out.direction[1] +
                       (out.omega[2] - rate[2]) * out.direction[2];
        for (int i = 0; i < 3; ++i) tw[i] = b.twist_damping * spin * out.direction[i];
      }
      ri.ApplyTransposed(tw, w.torque);  // the vehicle takes it in its body frame
      for (int i = 0; i < 3; ++i) torque_on_beam[i] += moment[i] - tw[i];
    }
    // The beam's derivatives.
    const T* q = beam + bs::kQuat;
    const T& p = omega_body[0];
    const T& qq = omega_body[1];
    const T& r = omega_body[2];
    for (int i = 0; i < 3; ++i) {
      dbeam[bs::kPos + i] = beam[bs::kVel + i];
      dbeam[bs::kVel + i] = force_on_beam[i] / b.mass;
    }
    // q̇ = ½ q ⊗ (0, ω_b).
    dbeam[bs::kQuat + 0] = T(-0.5) * (q[1] * p + q[2] * qq + q[3] * r);
    dbeam[bs::kQuat + 1] = T(0.5) * (q[0] * p + q[2] * r - q[3] * qq);
    dbeam[bs::kQuat + 2] = T(0.5) * (q[0] * qq + q[3] * p - q[1] * r);
    dbeam[bs::kQuat + 3] = T(0.5) * (q[0] * r + q[1] * qq - q[2] * p);
    T tau[3];
    rb.ApplyTransposed(torque_on_beam, tau);
    // Euler's equations with I_b = diag(I_axial, I_t, I_t).
    const P ia = b.inertia_axial, it = b.inertia_transverse;
    dbeam[bs::kRate + 0] = tau[0] / ia;
    dbeam[bs::kRate + 1] = (tau[1] - (ia - it) * r * p) / it;
    dbeam[bs::kRate + 2] = (tau[2] - (it - ia) * p * qq) / it;
    return out;
  }

  /// The wind's drag c_b (air − v_b) on the beam, at its centre (docs/model.md §11), added to its
  /// acceleration [m/s²].
  template <class T, class P>
  static void AddPayloadDrag(const ModelT<P>& m, const P& drag, const T air[3], const T* beam,
                             T* dbeam) {
    namespace bs = beam_state;
    for (int i = 0; i < 3; ++i) {
      dbeam[bs::kVel + i] += drag * (air[i] - beam[bs::kVel + i]) / m.beam.mass;
    }
  }

  /// What the follower's sensors are exposed to: the grip force on it [N] with the static share
  /// m_P g/2 e3 added back (so that it is 0 at hover: the law of docs/model.md §9), and the beam's
  /// direction with its first two derivatives (ḋ = ω × d, d̈ = α × d + ω × (ω × d)).
  template <class T, class P>
  static CouplingReading<T> Sense(const ModelT<P>& m, const Interaction<T>& in, const T* dbeam,
                                  const T* /*leader_acc*/) {
    namespace bs = beam_state;
    CouplingReading<T> y;
    for (int i = 0; i < 3; ++i) y.force[i] = in.wrench[1].force[i];
    y.force[2] += 0.5 * m.beam.estimated_mass * m.gravity;
    // α = R_b ω̇_b in the world frame (ω's derivative is the same seen from either frame).
    T alpha[3], wxd[3], wxwxd[3], axd[3];
    in.rotation.Apply(dbeam + bs::kRate, alpha);
    Cross(in.omega, in.direction, wxd);
    Cross(in.omega, wxd, wxwxd);
    Cross(alpha, in.direction, axd);
    for (int i = 0; i < 3; ++i) {
      y.direction[i] = in.direction[i];
      y.direction_rate[i] = wxd[i];
      y.direction_acc[i] = axd[i] + wxwxd[i];
    }
    return y;
  }

  /// At rest, level along x between the vehicles' start points, each end at its grip's static
  /// deflection δ below its vehicle, so that hover is an exact rest state.
  static void Initialize(const Model& m, double* beam) {
    namespace bs = beam_state;
    for (int i = 0; i < 3; ++i) {
      beam[bs::kPos + i] = 0.5 * (m.reference.start[i] + m.follower_start[i]);
      beam[bs::kVel + i] = m.start_velocity[i];
    }
    beam[bs::kPos + 2] -= m.beam.static_deflection;
    beam[bs::kQuat] = 1.0;
  }

  /// The time series' own columns (docs/cli.md): the beam's tilt from the horizontal (positive
  /// with the leader's end higher), both grip forces on the vehicles in the world frame, and the
  /// six-axis sensor's reading in the follower's body frame (the grip's force and moment on it).
  static void AddSignals(std::vector<SignalInfo>& s) {
    s.push_back({"beam_tilt_rad", "rad"});
    for (const char* who : {"leader", "follower"}) {
      for (const char* axis : {"x", "y", "z"}) {
        s.push_back({std::string("grip_") + who + "_force_" + axis + "_N", "N"});
      }
    }
    for (const char* axis : {"x", "y", "z"})
      s.push_back({std::string("sensor_force_") + axis + "_N", "N"});
    for (const char* axis : {"x", "y", "z"}) {
      s.push_back({std::string("sensor_torque_") + axis + "_Nm", "N*m"});
    }
  }

  static void WriteSignals(const Model&, const double* follower, const Interaction<double>& in,
                           double* out) {
    using std::asin;
    std::size_t k = 0;
    out[k++] = asin(in.direction[2]);
    for (const Wrench<double>& w : in.wrench) {
      for (double f : w.force) out[k++] = f;
    }
    const Mat3<double> rf = EulerRotation(EulerTrig<double>(follower));
    double body[3];
    rf.ApplyTransposed(in.wrench[1].force, body);
    for (double f : body) out[k++] = f;
    for (double t : in.wrench[1].torque) out[k++] = t;  // already in the body frame
  }

  /// The beam's tilt from the horizontal, asin(d_z) [rad] (the beam_tilt_rad signal).
  static double Tilt(const Model&, const double* /*leader*/, const double* /*follower*/,
                     const double* beam) {
    const Mat3<double> rb = QuaternionRotation(beam + beam_state::kQuat);
    return std::asin(std::clamp(rb.m[2][0], -1.0, 1.0));
  }

  /// docs/model.md §9: the beam's tilt reaching the limit, or a grip stretched beyond it, is
  /// divergence; a tilt beyond acceptance.max_tilt ends the run tilted (docs/model.md §12).
  static Departure Divergence(const Model& m, const double* leader, const double* follower,
                              const double* beam) {
    const Mat3<double> rb = QuaternionRotation(beam + beam_state::kQuat);
    const double d[3] = {rb.m[0][0], rb.m[1][0], rb.m[2][0]};
    if (std::abs(d[2]) >= m.beam.sin_divergence_tilt) {
      return {RunStatus::kDiverged, "the beam's tilt reached simulation.divergence_tilt"};
    }
    for (int k = 0; k < 2; ++k) {
      double r[3], s[3];
      GripGeometry(m.beam, k, beam, d, k == 0 ? leader : follower, r, s);
      if (s[0] * s[0] + s[1] * s[1] + s[2] * s[2] >
          m.beam.divergence_stretch * m.beam.divergence_stretch) {
        return {RunStatus::kDiverged, "a grip stretched beyond simulation.divergence_stretch"};
      }
    }
    if (std::abs(d[2]) > m.beam.sin_max_tilt) {
      return {RunStatus::kTilted, "the beam's tilt exceeded acceptance.max_tilt"};
    }
    return {};
  }
};

}  // namespace tandemtune::dynamics
