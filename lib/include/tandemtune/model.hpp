// The constant closed-loop model derived from a Scenario: everything the right-hand side needs,
// computed once per run configuration (docs/model.md §2–§4). Immutable and shared between threads;
// the per-run state lives in the integrator's workspace (simulator.hpp).
#pragma once

#include <array>
#include <cstddef>

#include "tandemtune/scenario.hpp"

namespace tandemtune {

/// One quadrotor with its inner attitude loop (docs/model.md §2).
struct VehicleModel {
  double mass = 0.0;             ///< m = mQ + mP/2, the mass this vehicle accelerates [kg]
  double hover_speed = 0.0;      ///< ω_h = √(m g / (4 kF)) [rpm]
  double thrust_constant = 0.0;  ///< kF [N/rpm²]
  double drag_constant = 0.0;    ///< kM [N·m/rpm²]
  double arm_length = 0.0;       ///< l [m]
  Axes inertia{};                ///< Ixx, Iyy, Izz [kg·m²]
  double rotor_rate = 0.0;       ///< 1/τ_m [1/s]
  // Inner attitude PD (eq. 6), [rpm/rad] and [rpm·s/rad].
  double kp_roll = 0.0, kd_roll = 0.0;
  double kp_pitch = 0.0, kd_pitch = 0.0;
  double kp_yaw = 0.0, kd_yaw = 0.0;
};

/// The whole two-vehicle closed loop in the paper coupling (docs/model.md §3–§4).
struct Model {
  Coupling coupling = Coupling::kPaper;
  double gravity = 0.0;  ///< g [m/s²]
  VehicleModel leader;
  VehicleModel follower;
  Axes leader_start{};    ///< [m]
  Axes follower_start{};  ///< (−L_b, 0, 0) [m]
  // Shaping filter and leader outer PD (docs/model.md §3, eq. 2).
  Axes target{};               ///< [m]
  double shaping_omega = 0.0;  ///< ω_n [rad/s]
  double shaping_zeta = 0.0;   ///< ζ [-]
  Axes leader_kp{};            ///< [1/s²]
  Axes leader_kd{};            ///< [1/s]
  // Follower admittance (docs/model.md §4, eqs. 10–12).
  Axes virtual_mass{};                  ///< m_v [kg]
  Axes damping{};                       ///< c [N·s/m]
  Axes stiffness{};                     ///< K [N/m]
  double accel_filter_rate = 0.0;       ///< N_a [1/s]
  double derivative_filter_rate = 0.0;  ///< N [1/s]
  double p_x = 0.0, p_y = 0.0;          ///< P_x = p_x/m, P_y = p_y/m [rad/N]
  double d_x = 0.0, d_y = 0.0;          ///< D_x, D_y [rad·s/N]
  double p_z = 0.0;                     ///< P_Z [rpm/N]
  double d_z = 0.0;                     ///< D_Z [rpm·s/N]
  // Divergence limits (docs/model.md §5).
  double divergence_angle = 0.0;       ///< [rad]
  double divergence_half_width = 0.0;  ///< [m]
};

/// P* = 1/(4 √(kF g m)) [rpm/N], m = mQ + mP/2 at the scenario's payload mass: the follower gain at
/// which its acceleration response matches the leader's (docs/model.md §5); the swept optimum lies
/// near it.
double AccelerationMatchingGain(const Scenario& scenario);

/// Derives the model from a scenario that passed Validate (docs/model.md §2: m, ω_h and the
/// designed attitude gains follow the payload mass).
Model BuildModel(const Scenario& scenario);

/// The state vector of the paper coupling: 50 doubles (docs/model.md §4). Offsets name each block
/// so that a second coupling can define its own layout.
namespace paper_state {
// Per vehicle (16): position p, velocity v [m, m/s], Euler angles η = (φ, θ, ψ) [rad], body rates
// ω = (p, q, r) [rad/s], rotor speeds ω_1..4 [rpm].
inline constexpr std::size_t kPos = 0, kVel = 3, kEuler = 6, kRate = 9, kRotor = 12;
inline constexpr std::size_t kVehicleSize = 16;
inline constexpr std::size_t kLeader = 0;
inline constexpr std::size_t kFollower = 16;
inline constexpr std::size_t kShapedPos = 32;         ///< r_d [m]
inline constexpr std::size_t kShapedVel = 35;         ///< ṙ_d [m/s]
inline constexpr std::size_t kContactPos = 38;        ///< p_c [m]
inline constexpr std::size_t kContactVel = 41;        ///< v_c [m/s]
inline constexpr std::size_t kFollowerAccel = 44;     ///< â_F, filtered IMU acceleration [m/s²]
inline constexpr std::size_t kForceErrorFilter = 47;  ///< s, filter state of ė [N]
inline constexpr std::size_t kSize = 50;
}  // namespace paper_state

using PaperState = std::array<double, paper_state::kSize>;

/// The initial state of docs/model.md §4: both at rest and level, rotors at ω_h, r_d at the
/// leader's start, p_c = p_F(0), v_c = 0, â_F = 0, s = 0.
PaperState InitialState(const Model& model);

}  // namespace tandemtune
