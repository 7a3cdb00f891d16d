// The constant closed-loop model derived from a Scenario: everything the right-hand side needs,
// computed once per run configuration (docs/model.md §2–§4), grouped by the part of the composed
// system that uses it. Immutable and shared between threads; the per-run state lives in the
// integrator's workspace (simulator.hpp).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "tandemtune/scenario.hpp"
#include "tandemtune/state_layout.hpp"
#include "tandemtune/vehicle.hpp"

namespace tandemtune {

/// The leader's reference: the target stepped at t = 0 and its shaping filter (docs/model.md §3).
struct ReferenceModel {
  Axes start{};                ///< the leader's start, r_d(0) [m]
  Axes target{};               ///< [m]
  double shaping_omega = 0.0;  ///< ω_n [rad/s]
  double shaping_zeta = 0.0;   ///< ζ [-]
};

/// The leader's outer PD loop (docs/model.md §3, article eq. 2).
struct LeaderLawModel {
  Axes kp{};  ///< [1/s²]
  Axes kd{};  ///< [1/s]
};

/// What the follower measures (docs/model.md §4): its force sensor and its IMU's filtered
/// acceleration.
struct SensorModel {
  double accel_filter_rate = 0.0;  ///< N_a [1/s]
};

/// The follower's admittance law (docs/model.md §4, article eqs. 10–12).
struct AdmittanceModel {
  Axes virtual_mass{};                      ///< m_v [kg]
  Axes damping{};                           ///< c [N·s/m]
  Axes stiffness{};                         ///< K [N/m]
  double derivative_filter_rate = 0.0;      ///< N [1/s]
  double p_x = 0.0, p_y = 0.0;              ///< P_x = p_x/m, P_y = p_y/m [rad/N]
  double d_x = 0.0, d_y = 0.0;              ///< D_x, D_y [rad·s/N]
  double p_z = 0.0;                         ///< P_Z [rpm/N]
  double d_z = 0.0;                         ///< D_Z [rpm·s/N]
  bool far_end[3] = {false, false, false};  ///< far_end law: the axes rebuilt from the beam
};

/// The beam and its grips in the physical coupling (docs/model.md §9).
struct BeamModel {
  double mass = 0.0;                 ///< m_P [kg]
  double estimated_mass = 0.0;       ///< m̂_P, whose weight share the sensor removes (M46) [kg]
  double half_length = 0.0;          ///< L_b/2 [m]
  double inertia_axial = 0.0;        ///< m_P r_b²/2 [kg·m²]
  double inertia_transverse = 0.0;   ///< m_P (3 r_b² + L_b²)/12 [kg·m²]
  double static_deflection = 0.0;    ///< δ = m_P g / (2 k_g), each grip at hover [m]
  bool rigid = false;                ///< rigid grips (a moment) or pins
  double stiffness = 0.0;            ///< k_g [N/m]
  double damping = 0.0;              ///< c_g [N·s/m]
  double twist_damping = 0.0;        ///< c_t [N·m·s/rad]
  double rot_stiffness = 0.0;        ///< k_r [N·m/rad]
  double rot_damping = 0.0;          ///< c_r [N·m·s/rad]
  double sin_divergence_tilt = 0.0;  ///< sin of the tilt that diverges [-]
  double divergence_stretch = 0.0;   ///< [m]
};

/// What one Monte Carlo sample's truth adds to the design (docs/model.md §11): the constant parts
/// (biases, the mean wind, the drags) and the parameters of its held noise, which
/// DisturbanceGenerator (disturbance.hpp) turns into the inputs of each output interval. Inactive
/// in the design model itself.
struct DisturbanceModel {
  bool active = false;      ///< this model is a sample's truth with disturbances
  bool held = false;        ///< ... some of them noise, held over each output interval
  bool fixed_step = false;  ///< the scenario's samples have held noise: every run of it uses RK4
  bool wind = false;        ///< a mean wind or turbulence acts through the drags
  Axes force_bias{};        ///< this sample's force sensor bias [N]
  Axes accel_bias{};        ///< this sample's accelerometer bias [m/s²]
  Axes wind_mean{};         ///< [m/s]
  double drag = 0.0;        ///< each vehicle's [N·s/m]
  double beam_drag = 0.0;   ///< the physical beam's [N·s/m]
  // The held noise: key (seed, sample) of its generator, the hold Δt_out and the spectra.
  std::uint64_t seed = 0, sample = 0;
  double hold_step = 0.0;            ///< Δt_out [s]
  double force_noise = 0.0;          ///< σ_F at the sensor's output [N]
  double force_bandwidth = 0.0;      ///< f_F; 0: white [Hz]
  double accel_noise = 0.0;          ///< σ_a [m/s²]
  double leader_noise = 0.0;         ///< σ_p [m]
  double turbulence = 0.0;           ///< σ_g of each gust component [m/s]
  double gust_tau_horizontal = 0.0;  ///< L_u / V [s]
  double gust_tau_vertical = 0.0;    ///< L_w / V [s]
};

/// Which composition of parts the model is (closed_loop.hpp): the coupling, the sensor and the
/// follower law.
enum class SystemKind {
  kPaperForce,
  kPaperPosition,
  kPhysicalForce,
  kPhysicalFarEnd,
  kPhysicalPosition
};

/// The whole two-vehicle closed loop.
struct Model {
  SystemKind system = SystemKind::kPaperForce;
  const StateLayout* layout =
      nullptr;           ///< the composition's layout (static, never null once built)
  double gravity = 0.0;  ///< g [m/s²]
  VehicleModel leader;
  VehicleModel follower;
  Axes follower_start{};  ///< (−L_b, 0, 0) [m]
  ReferenceModel reference;
  LeaderLawModel leader_law;
  SensorModel sensor;
  AdmittanceModel admittance;
  BeamModel beam;  ///< physical coupling only
  DisturbanceModel disturbance;
  bool track_effort = false;  ///< the metric sink also measures the follower's rotor effort
  bool track_tilt = false;    ///< ... and the beam's peak tilt
  // Divergence limits (docs/model.md §5).
  double divergence_angle = 0.0;       ///< [rad]
  double divergence_half_width = 0.0;  ///< [m]
};

/// A vehicle's body from its parameters `body` (docs/model.md §2, §9): the mass it accelerates
/// (m_Q, plus m_P/2 of the scenario's payload in the paper coupling), kF, kM, the inertia and the
/// rotor lag. Its controller (gains, ω_h, trim mass) is not touched.
void SetVehicleBody(const Scenario& scenario, const VehicleParams& body, VehicleModel& v);

/// The beam and its grips of the scenario (docs/model.md §9), at its payload mass.
BeamModel BuildBeam(const Scenario& scenario);

/// P* = 1/(4 √(kF g m)) [rpm/N], m = mQ + mP/2 at the scenario's payload mass: the follower gain at
/// which its acceleration response matches the leader's (docs/model.md §5); the swept optimum lies
/// near it.
double AccelerationMatchingGain(const Scenario& scenario);

/// Derives the model from a scenario that passed Validate (docs/model.md §2: m, ω_h and the
/// designed attitude gains follow the payload mass).
Model BuildModel(const Scenario& scenario);

/// The initial state of docs/model.md §4 into `x` (model.layout->size() values): both at rest and
/// level, rotors at ω_h, r_d at the leader's start, the law's contact motion at the follower, every
/// filter at zero.
void InitialState(const Model& model, std::span<double> x);

/// The values of every signal of model.layout at state `x`, into `out` (layout->signals().size()).
void EvaluateSignals(const Model& model, std::span<const double> x, std::span<double> out);

/// Why state `x` has left the coupling's own valid region (the physical beam's tilt or a grip's
/// stretch, docs/model.md §9), or nullptr.
const char* CouplingDivergence(const Model& model, std::span<const double> x);
/// The beam's tilt from the horizontal at state `x` [rad]: the physical beam's axis, or in the
/// paper coupling the line from the follower to the leader.
double BeamTilt(const Model& model, std::span<const double> x);

/// The Jacobian ∂f/∂x of EvaluateDerivatives at `x`, exact, by forward-mode automatic
/// differentiation of the templated right-hand side; column-major into `jacobian` (n·n values,
/// n = layout->size()), with f(x) into `dx`.
void EvaluateJacobian(const Model& model, const double* x, double* dx, double* jacobian);

/// Where the Jacobian of this model can be nonzero near `x`: column-major n·n flags into
/// `pattern`, 1 on the diagonal and wherever EvaluateJacobian is nonzero (or not finite) at `x`
/// or at two fixed perturbations of it, each state moved by up to 5 % of (1 + |x_i|). A term that
/// vanishes at one state (a zero angle, rate or force) does not vanish at all three; a term that
/// is zero for this model at every state (a zero gain) is left out. `scratch` holds n·n values.
void JacobianPattern(const Model& model, std::span<const double> x, double* scratch, char* pattern);

}  // namespace tandemtune
