// How the follower flies: the follower-law part of the composed closed loop (closed_loop.hpp). From
// the measurement, the follower's own states and the law's states to an attitude command and the
// law's state derivatives. `leader` is the leader's true state: only the position benchmark reads
// it (a follower with a link to the leader), the force-only laws never do.
#pragma once

#include <cstddef>
#include <string_view>
#include <vector>

#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/lanes.hpp"
#include "tandemtune/core/leader_law.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/sensor.hpp"

namespace tandemtune::dynamics {

/// The article's admittance law, `force` (docs/model.md §4, article eqs. 10–12, sign per §8): the
/// contact motion dead-reckoned from the force, the admittance force error e, its filtered
/// derivative, and the commands θ^d = P_x e_x + D_x ė_x, φ^d = −(P_y e_y + D_y ė_y),
/// Δω_F = P_Z e_z + D_Z ė_z. States: p_c [m], v_c [m/s], s [N] (the derivative filter).
struct AdmittanceLaw {
  static constexpr std::string_view kName = "force";
  static constexpr std::size_t kStates = 9;
  static constexpr std::size_t kContactPos = 0, kContactVel = 3, kFilter = 6;
  static constexpr bool kReadsFarEnd = false;
  static constexpr bool kNeedsBeam = false;

  /// Admittance force error of one axis (eqs. 10–12) [N], from the force F, the contact
  /// acceleration a_c, the IMU's â_F and the contact motion relative to the follower.
  template <class T, class P>
  static T AxisError(const AdmittanceModelT<P>& a, int i, const T& force, const T& a_c,
                     const T& accel, const T& rel_vel, const T& rel_pos) {
    return force + a.virtual_mass[i] * (a_c - accel) + a.damping[i] * rel_vel +
           a.stiffness[i] * rel_pos;
  }

  /// The filtered derivative ṡ = N (e − s), ė ≈ N (e − s) [N/s], and the commands (eq. 12 with
  /// eq. 3's pairing: θ along x, φ along y).
  template <class T, class P>
  static AttitudeCommand<T> Commands(const AdmittanceModelT<P>& a, const T e[3], const T* law,
                                     T* dlaw) {
    T e_dot[3];
    for (int i = 0; i < 3; ++i) {
      e_dot[i] = a.derivative_filter_rate * (e[i] - law[kFilter + i]);
      dlaw[kFilter + i] = e_dot[i];
    }
    return {-(a.kp_y * e[1] + a.kd_y * e_dot[1]), a.kp_x * e[0] + a.kd_x * e_dot[0],
            a.p_z * e[2] + a.d_z * e_dot[2]};
  }

  /// Axis i dead-reckoned from the force (eq. 17: v̇_c = a_c = F/m): the contact motion's
  /// derivatives into dlaw, and the axis's admittance force error [N].
  template <class T, class P>
  static T DeadReckonedError(const ModelT<P>& m, const Measurement<T>& y, const T* follower,
                             const T* law, T* dlaw, int i) {
    namespace vs = vehicle_state;
    const T a_c = y.force[i] / m.follower.trim_mass;
    dlaw[kContactPos + i] = law[kContactVel + i];
    dlaw[kContactVel + i] = a_c;
    return AxisError(m.admittance, i, y.force[i], a_c, y.accel[i],
                     law[kContactVel + i] - follower[vs::kVel + i],
                     law[kContactPos + i] - follower[vs::kPos + i]);
  }

  /// The contact motion starts at the follower, moving with it, every filter at zero
  /// (docs/model.md §4).
  static void Initialize(const Model& m, double* law) {
    for (int i = 0; i < 3; ++i) {
      law[kContactPos + i] = m.follower_start[i];
      law[kContactVel + i] = m.start_velocity[i];
    }
  }

  template <class T, class P>
  static AttitudeCommand<T> Command(const ModelT<P>& m, const Measurement<T>& y, const T* follower,
                                    const T* law, T* dlaw, const T* /*leader*/) {
    T e[3];
    for (int i = 0; i < 3; ++i) e[i] = DeadReckonedError(m, y, follower, law, dlaw, i);
    return Commands(m.admittance, e, law, dlaw);
  }
};

/// `force_washout` (docs/model.md §4, M17a): the article's law with a washout on the dead-reckoned
/// contact motion. Its position and velocity leak towards the follower's own at the rate ω_w:
/// ṗ_c = v_c − ω_w (p_c − p_F), v̇_c = F/m − ω_w (v_c − v_F). A constant force bias b then
/// moves the rebuilt contact by a bounded b/(m ω_w) [m/s] and b/(m ω_w²) [m] instead of
/// b t²/(2m): the reference no longer runs away. ω_w = 0 is the article's law, bit for bit. Same
/// states as the force law.
struct ForceWashoutLaw {
  static constexpr std::string_view kName = "force_washout";
  static constexpr std::size_t kStates = AdmittanceLaw::kStates;
  static constexpr bool kReadsFarEnd = false;
  static constexpr bool kNeedsBeam = false;
  static constexpr std::size_t kRate = 0;  // place in kSettings
  static constexpr PartSetting kSettings[] = {
      {"rate", "1/s",
       "omega_w, the rate at which the dead-reckoned contact motion leaks towards the "
       "follower's own",
       0.0, 1e3, false, false, 0.5}};

  static void Initialize(const Model& m, double* law) { AdmittanceLaw::Initialize(m, law); }

  template <class T, class P>
  static AttitudeCommand<T> Command(const ModelT<P>& m, const Measurement<T>& y, const T* follower,
                                    const T* law, T* dlaw, const T* /*leader*/) {
    namespace vs = vehicle_state;
    using L = AdmittanceLaw;
    const P rate = m.law_settings.values[kRate];
    T e[3];
    for (int i = 0; i < 3; ++i) {
      e[i] = L::DeadReckonedError(m, y, follower, law, dlaw, i);
      dlaw[L::kContactPos + i] -= rate * (law[L::kContactPos + i] - follower[vs::kPos + i]);
      dlaw[L::kContactVel + i] -= rate * (law[L::kContactVel + i] - follower[vs::kVel + i]);
    }
    return L::Commands(m.admittance, e, law, dlaw);
  }
};

/// `far_end` (docs/model.md §9): in the far-end axes the contact motion is rebuilt from the beam's
/// far end instead of dead-reckoned: p_c − p_F = L_b (d − d₀), v_c − v_F = L_b ḋ, a_c = â_far, the
/// IMU filter of a_F + L_b d̈, and F := m a_c; the other axes are the force law's. d₀ = e1, the
/// beam's direction at t = 0. Same states as the force law (the rebuilt axes' p_c, v_c are held).
struct FarEndLaw {
  static constexpr std::string_view kName = "far_end";
  static constexpr std::size_t kStates = AdmittanceLaw::kStates;
  static constexpr bool kReadsFarEnd = true;
  static constexpr bool kNeedsBeam = true;
  static constexpr std::string_view kWhyBeam = "it reads the beam's direction at the grip";
  static void Initialize(const Model& m, double* law) { AdmittanceLaw::Initialize(m, law); }

  template <class T, class P>
  static AttitudeCommand<T> Command(const ModelT<P>& m, const Measurement<T>& y, const T* follower,
                                    const T* law, T* dlaw, const T* /*leader*/) {
    T e[3];
    Errors(m, y, follower, law, dlaw, e);
    return AdmittanceLaw::Commands(m.admittance, e, law, dlaw);
  }

  /// The admittance force error e of every axis [N]: rebuilt from the far end in its axes,
  /// dead-reckoned in the others (their contact motion's derivatives into dlaw).
  template <class T, class P>
  static void Errors(const ModelT<P>& m, const Measurement<T>& y, const T* follower, const T* law,
                     T* dlaw, T e[3]) {
    using L = AdmittanceLaw;
    const AdmittanceModelT<P>& a = m.admittance;
    const P mass = m.follower.trim_mass, length = 2.0 * m.beam.half_length;
    for (int i = 0; i < 3; ++i) {
      if (!a.far_end[i]) {
        e[i] = L::DeadReckonedError(m, y, follower, law, dlaw, i);
        continue;
      }
      const T a_c = y.far_accel[i];
      dlaw[L::kContactPos + i] = T(0.0);
      dlaw[L::kContactVel + i] = T(0.0);
      e[i] = L::AxisError(a, i, T(mass * a_c), a_c, y.accel[i], T(length * y.direction_rate[i]),
                          T(length * (y.direction[i] - (i == 0 ? 1.0 : 0.0))));
    }
  }
};

/// `far_end_integral` (docs/model.md §9, M48a): far_end with integral action on the height error
/// the beam shows, h = L_b d_z (the far grip's height over the follower's grip, read from the
/// beam's direction at the grip) [m]: Δω_F = P_Z (e_z + k_I ξ) + D_Z ė_z with ξ̇ = h: k_I ξ [N] is
/// an integral spring beside the admittance spring K_z h of e_z. In steady state ξ̇ = 0 forces h =
/// 0, so a constant trim error (a thrust constant or a payload mass the follower got wrong) leaves
/// no standing error, where far_end keeps ΔT_F / (G K_z). Anti-windup by clamping: ξ holds where
/// the integral's share K_I ξ has reached ±u_I,max and h pushes it further, and where the
/// collective ω_h + Δω_F has reached a rotor bound in the direction h pushes it. Settings: k_I
/// [N/(m·s)] (follower.far_end_integral.gain) and u_I,max [rpm] (follower.far_end_integral.limit).
/// States: far_end's nine, then ξ [m·s], starting at 0.
struct FarEndIntegralLaw {
  static constexpr std::string_view kName = "far_end_integral";
  static constexpr std::size_t kStates = FarEndLaw::kStates + 1;
  static constexpr std::size_t kIntegral = FarEndLaw::kStates;
  static constexpr bool kReadsFarEnd = true;
  static constexpr bool kNeedsBeam = true;
  static constexpr std::string_view kWhyBeam = FarEndLaw::kWhyBeam;
  static constexpr std::size_t kGain = 0, kLimit = 1;  // places in kSettings
  static constexpr PartSetting kSettings[] = {
      {"gain", "N/(m*s)",
       "k_I, the integral spring's rate: k_I times the integral of the height error", 0.0, 1e4,
       false, false, 20.0},
      {"limit", "rpm", "u_I,max, the most the integral adds to or takes from the collective", 0.0,
       1e5, false, false, 2000.0}};

  /// Its own signal: the integral's share of the collective, K_I ξ [rpm].
  static void AddSignals(std::vector<SignalInfo>& signals) {
    signals.push_back({"follower_integral_rpm", "rpm"});
  }
  static std::size_t WriteSignals(const Model& m, const double* law, double* out) {
    out[0] = IntegralGain(m) * law[kIntegral];
    return 1;
  }

  static void Initialize(const Model& m, double* law) {
    FarEndLaw::Initialize(m, law);
    law[kIntegral] = 0.0;
  }

  /// K_I = P_Z k_I [rpm/(m·s)].
  template <class P>
  static P IntegralGain(const ModelT<P>& m) {
    return m.admittance.p_z * m.law_settings.values[kGain];
  }

  template <class T, class P>
  static AttitudeCommand<T> Command(const ModelT<P>& m, const Measurement<T>& y, const T* follower,
                                    const T* law, T* dlaw, const T* /*leader*/) {
    T e[3];
    FarEndLaw::Errors(m, y, follower, law, dlaw, e);
    AttitudeCommand<T> command = AdmittanceLaw::Commands(m.admittance, e, law, dlaw);
    const T share = IntegralGain(m) * law[kIntegral];
    command.collective += share;
    const T h = (2.0 * m.beam.half_length) * y.direction[2];
    const T limit(m.law_settings.values[kLimit]), zero(0.0);
    using lanes::And, lanes::Or;
    auto hold = Or(And(share >= limit, h > zero), And(share <= -limit, h < zero));
    if (m.follower.rotor_limits) {
      const T base = m.follower.hover_speed + command.collective;
      hold = Or(hold, Or(And(base >= T(m.follower.rotor_max), h > zero),
                         And(base <= T(m.follower.rotor_min), h < zero)));
    }
    dlaw[kIntegral] = lanes::Select(hold, zero, h);
    return command;
  }
};

/// `position` (docs/model.md §9), a benchmark, not a force-only law: the follower is told the
/// leader's position and velocity and tracks them offset by (−L_b, 0, 0) with the leader's PD gains
/// and the leader's mapping to attitude and collective (eqs. 2–4). No states.
struct PositionLaw {
  static constexpr std::string_view kName = "position";
  static constexpr std::size_t kStates = 0;
  static constexpr bool kReadsFarEnd = false;
  static constexpr bool kNeedsBeam = false;
  static void Initialize(const Model&, double*) {}

  template <class T, class P>
  static AttitudeCommand<T> Command(const ModelT<P>& m, const Measurement<T>& /*y*/,
                                    const T* follower, const T* /*law*/, T* /*dlaw*/,
                                    const T* leader) {
    namespace vs = vehicle_state;
    T a_d[3];
    for (int i = 0; i < 3; ++i) {
      const T target = leader[vs::kPos + i] + (m.follower_start[i] - m.reference.start[i]);
      a_d[i] = m.leader_law.kp[i] * (target - follower[vs::kPos + i]) +
               m.leader_law.kd[i] * (leader[vs::kVel + i] - follower[vs::kVel + i]);
    }
    return LeaderLaw::Attitude(m, m.follower, a_d);
  }
};

}  // namespace tandemtune::dynamics

namespace tandemtune::dynamics {

/// A follower controller sampled outside the loop (software in the loop, sampled.hpp): the
/// commands it gave at its last sample, held until its next (a zero-order hold), are this part's
/// states, with zero derivatives, so that an integrator keeps them exactly between samples; the
/// sampled run writes them at each sample. kFarEnd: composed with the sensor of a law that reads
/// the far end. Not a scenario's law: it is never in the library's list. States: φ^d, θ^d [rad],
/// Δω_F [rpm].
template <bool kFarEnd>
struct HeldCommandLawT {
  static constexpr std::string_view kName = kFarEnd ? "held_command_far_end" : "held_command";
  static constexpr std::size_t kStates = 3;
  static constexpr std::size_t kRoll = 0, kPitch = 1, kCollective = 2;
  static constexpr bool kReadsFarEnd = kFarEnd;
  static constexpr bool kNeedsBeam = false;
  static void Initialize(const Model&, double* law) {
    for (std::size_t i = 0; i < kStates; ++i) law[i] = 0.0;
  }

  template <class T, class P>
  static AttitudeCommand<T> Command(const ModelT<P>&, const Measurement<T>&, const T*, const T* law,
                                    T* dlaw, const T*) {
    for (std::size_t i = 0; i < kStates; ++i) dlaw[i] = T(0.0);
    return {law[kRoll], law[kPitch], law[kCollective]};
  }
};

}  // namespace tandemtune::dynamics
