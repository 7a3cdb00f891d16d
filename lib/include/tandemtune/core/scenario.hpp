// The scenario: the constant description of one closed-loop experiment (vehicles, controllers,
// manoeuvre, numerics, metric). Every field defaults to the embedded paper scenario (docs/model.md
// §2–§5). A Scenario is plain data; `Validate` checks it and `BuildModel` (model.hpp) derives the
// constants the right-hand side needs. The YAML schema is in scenario_schema.hpp.
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "tandemtune/core/status.hpp"

namespace tandemtune {

/// Three values, one per inertial axis (x, y, z).
using Axes = std::array<double, 3>;
/// Three values of a parameter type P: double, or a SIMD batch of one value per run (batch.hpp).
template <class P>
using AxesOf = std::array<P, 3>;

/// Vehicle parameters, identical for leader and follower (docs/model.md §2).
struct VehicleParams {
  double mass = 1.0;                  ///< quadrotor mass mQ [kg]
  double thrust_constant = 0.14e-6;   ///< kF, F_i = kF ω_i² [N/rpm²]
  double drag_constant = 4.6e-9;      ///< kM, M_i = kM ω_i² [N·m/rpm²]
  double arm_length = 0.21;           ///< l [m]
  Axes inertia = {0.15, 0.15, 0.22};  ///< diag(Ixx, Iyy, Izz) [kg·m²]
  double rotor_time_constant = 0.03;  ///< τ_m, first-order rotor-speed lag [s]
  /// Rotor-speed bounds the mixer saturates each command to (docs/model.md §10); rotor_max = 0
  /// is the coupling's default: no bounds on the paper coupling (the article's model),
  /// [rotor_min, kPhysicalRotorMax] on the physical one (RotorBounds) [rpm].
  double rotor_min = 0.0;
  double rotor_max = 0.0;
  bool operator==(const VehicleParams&) const = default;
};

/// The beam both vehicles carry; each carries half of its mass (docs/model.md §2). In the physical
/// coupling it is a thin cylinder of its own (docs/model.md §9).
struct PayloadParams {
  double mass = 5.0;         ///< mP [kg] (the article's run; swept 0–5 kg)
  double beam_length = 2.0;  ///< L_b; the follower starts at (−L_b, 0, 0) [m]
  double radius = 0.025;     ///< r_b, the beam's radius (physical coupling) [m]
  bool operator==(const PayloadParams&) const = default;
};

/// Explicit inner-loop gains (eq. 6). When given, they stay fixed while the mass is swept.
struct AttitudeGains {
  double kp_roll = 0.0;   ///< kPφ [rpm/rad]
  double kd_roll = 0.0;   ///< kDφ [rpm·s/rad]
  double kp_pitch = 0.0;  ///< kPθ [rpm/rad]
  double kd_pitch = 0.0;  ///< kDθ [rpm·s/rad]
  double kp_yaw = 0.0;    ///< kPψ [rpm/rad]
  double kd_yaw = 0.0;    ///< kDψ [rpm·s/rad]
  bool operator==(const AttitudeGains&) const = default;
};

enum class AttitudeGainMode { kDesigned, kExplicit };

/// Inner attitude loop design (docs/model.md §2). Gains are designed from the plant, so they follow
/// the mass through ω_h, unless `gain_mode` is explicit.
struct AttitudeParams {
  double omega_roll_pitch = 8.0;  ///< ω_a, roll/pitch closed-loop bandwidth [rad/s]
  double zeta_roll_pitch = 0.9;   ///< ζ_a, roll/pitch damping ratio [-]
  double omega_yaw = 4.0;         ///< ω_ψ, yaw bandwidth [rad/s]
  double zeta_yaw = 1.0;          ///< ζ_ψ, yaw damping ratio [-]
  AttitudeGainMode gain_mode = AttitudeGainMode::kDesigned;
  AttitudeGains explicit_gains;  ///< used only when gain_mode is kExplicit
  bool operator==(const AttitudeParams&) const = default;
};

/// What the leader flies (docs/model.md §3): kStep, a step of its target shaped per axis; kLogged,
/// the reference of a flight log (ManoeuvreLog), from manoeuvre.log_start on.
enum class ManoeuvreKind { kStep, kLogged };

/// A logged manoeuvre's samples (docs/model.md §3, "A logged manoeuvre"): the leader's reference
/// position per axis at ascending times, and its velocity where the log has one. Read by the
/// front end from the file `ManoeuvreParams::log` names (engine/manoeuvre_log.hpp).
struct ManoeuvreLog {
  std::vector<double> t;                   ///< strictly ascending [s]
  std::array<std::vector<double>, 3> pos;  ///< r_d at t [m]
  std::array<std::vector<double>, 3> vel;  ///< ṙ_d at t [m/s]; empty without velocity columns
  bool operator==(const ManoeuvreLog&) const = default;
  /// r_d(at) [m] and ṙ_d(at) [m/s] for t.front() ≤ at ≤ t.back(): linear between samples, or the
  /// cubic Hermite of the positions and velocities where the log has them.
  void At(double at, double r[3], double v[3]) const;
};

/// The manoeuvre (docs/model.md §3).
struct ManoeuvreParams {
  ManoeuvreKind kind = ManoeuvreKind::kStep;
  Axes target = {1.15, 1.0, 1.3};  ///< leader target position, stepped at t = 0 [m]
  double shaping_omega = 0.9;      ///< ω_n of the critically damped shaping filter [rad/s]
  double shaping_zeta = 1.0;       ///< ζ of the shaping filter [-]
  /// kLogged: the CSV it flies (relative to the working directory), and the log's time flown at
  /// t = 0 [s].
  std::string log;
  double log_start = 0.0;
  /// kLogged: the log's samples, once the front end has read them (nullptr before).
  std::shared_ptr<const ManoeuvreLog> log_data;
  bool operator==(const ManoeuvreParams& o) const {
    return kind == o.kind && target == o.target && shaping_omega == o.shaping_omega &&
           shaping_zeta == o.shaping_zeta && log == o.log && log_start == o.log_start &&
           (log_data == o.log_data || (log_data && o.log_data && *log_data == *o.log_data));
  }
};

/// Leader outer PD loop (eq. 2).
struct LeaderParams {
  Axes kp = {1.5, 1.5, 3.0};  ///< position gains kP [1/s²]
  Axes kd = {2.0, 2.0, 3.5};  ///< velocity gains kD [1/s]
  bool operator==(const LeaderParams&) const = default;
};

/// Follower admittance controller (docs/model.md §4, eqs. 10–12).
/// What the follower measures (docs/design.md, the sensor part): kForceImu, the force at its grip
/// exactly and its own acceleration through a first-order IMU filter (docs/model.md §4).
enum class SensorKind { kForceImu };

/// The follower's law (docs/design.md, the follower-law part; docs/model.md §4, §9): kForce, the
/// article's admittance law on the measured force; kFarEnd, the same law with the contact motion
/// rebuilt from the beam's far end in the far-end axes (physical coupling only); kPosition, a
/// benchmark told the leader's position and velocity, tracking them with the leader's PD gains.
enum class FollowerLawKind { kForce, kFarEnd, kPosition };

/// The axes in which the far_end law rebuilds the contact motion from the beam's far end: the
/// non-empty subsets of {x, y, z}, named "x", "y", "z", "xy", "xz", "yz", "xyz".
enum class AxisSet { kX, kY, kZ, kXY, kXZ, kYZ, kXYZ };
/// Whether axis i (0 = x, 1 = y, 2 = z) is in the set.
bool Contains(AxisSet set, int axis);

struct FollowerParams {
  SensorKind sensor = SensorKind::kForceImu;
  FollowerLawKind law = FollowerLawKind::kForce;
  AxisSet far_end_axes = AxisSet::kYZ;   ///< the far_end law's rebuilt axes
  Axes virtual_mass = {0.3, 0.3, 0.3};   ///< m_v [kg]
  Axes damping = {3.0, 3.0, 3.0};        ///< c [N·s/m]
  Axes stiffness = {1.0, 1.0, 1.0};      ///< K [N/m]
  double accel_filter_rate = 20.0;       ///< N_a, IMU acceleration filter [1/s]
  double derivative_filter_rate = 50.0;  ///< N, filtered derivative of e [1/s]
  double p_x = 0.08;                     ///< P_x·m: P_x = p_x / m [rad·kg/N]
  double p_y = 0.08;                     ///< P_y·m: P_y = p_y / m [rad·kg/N]
  double d_x = 0.02;                     ///< D_x·m: D_x = d_x / m [rad·s·kg/N]
  double d_y = 0.02;                     ///< D_y·m: D_y = d_y / m [rad·s·kg/N]
  double p_z = 200.0;                    ///< P_Z, the tuned vertical gain [rpm/N]
  double d_z = 2.0;                      ///< D_Z [rpm·s/N]
  bool operator==(const FollowerParams&) const = default;
};

/// How the two vehicles are coupled: kPaper, they never touch and the follower's sensor is handed
/// the leader's net force (docs/model.md §4); kPhysical, both hold a rigid beam through grips
/// (docs/model.md §9).
enum class Coupling { kPaper, kPhysical };

/// The grips of the physical coupling (docs/model.md §9): pin carries no moment (a spherical joint
/// with a small twist damping about the beam's axis); rigid also carries a moment.
enum class GripKind { kPin, kRigid };

struct GripParams {
  GripKind kind = GripKind::kPin;
  double stiffness = 2e4;       ///< k_g [N/m]
  double damping = 100.0;       ///< c_g [N·s/m]
  double twist_damping = 0.01;  ///< c_t, pin only, about the beam's axis [N·m·s/rad]
  double rot_stiffness = 2000;  ///< k_r, rigid only [N·m/rad]
  double rot_damping = 20.0;    ///< c_r, rigid only [N·m·s/rad]
  bool operator==(const GripParams&) const = default;
};

/// kRk4: classical RK4, fixed step dividing Δt_out (the docs/model.md §5 form). kRk4Dense: the same
/// RK4 with a larger fixed step and cubic Hermite dense output at every sample (the fast path,
/// docs/performance.md). kCvode: SUNDIALS CVODE (Adams or BDF, cvode_method), the accuracy
/// reference. kAuto: rk4_dense for the paper coupling; for the stiff physical one rk4_dense at a
/// step from its fastest mode, or CVODE BDF where that is too fast (stiff_method; ResolveRun).
/// kDp5: the Dormand–Prince fifth-order solution at the fixed step dense_step; kDopri5: the
/// 5(4) pair with step control at rtol and atol; both with their continuous
/// extension at the samples (docs/performance.md, "Fewer evaluations").
/// kDirk: ARKODE's diagonally implicit RK (order 4), at rtol/atol, with BDF's Newton setup.
/// Each has its row (name, maker, fixed step) in run_numerics.cpp.
enum class IntegratorKind { kRk4, kCvode, kRk4Dense, kAuto, kDp5, kDopri5, kDirk };
inline constexpr std::size_t kIntegratorKinds = 7;

/// CVODE's method: Adams–Moulton with fixed-point iteration (the non-stiff reference), or BDF with
/// a Newton iteration (for stiff systems; its linear solver is cvode_linear_solver).
enum class CvodeMethod { kAdams, kBdf };

/// What `integrator: auto` does on the stiff physical coupling (docs/performance.md, "The stiff
/// path"): kExplicit, rk4_dense in SIMD batches at the step stiff_step_factor / ρ, ρ the fastest
/// mode's rate at the initial state, where that step is at least stiff_min_step, else BDF; kBdf,
/// CVODE BDF always.
enum class StiffMethod { kExplicit, kBdf };

/// The Jacobian CVODE's Newton iteration uses: kAutodiff, exact, from the templated right-hand
/// side with forward-mode automatic differentiation; kDifferences, CVODE's difference quotients.
enum class JacobianKind { kAutodiff, kDifferences };

/// The Newton iteration's linear solver: kSparse, KLU on the Jacobian's sparsity pattern (needs
/// the exact Jacobian); kDense, Eigen's LU of the full matrix; kAuto, sparse with kAutodiff and
/// dense with kDifferences (CVODE's difference quotients fill a dense matrix).
enum class LinearSolverKind { kAuto, kSparse, kDense };

/// Numerics of one run (docs/model.md §5).
struct SimulationParams {
  double horizon = 15.0;       ///< T [s]
  double output_step = 0.004;  ///< Δt_out, metric and CSV sampling period [s]
  IntegratorKind integrator = IntegratorKind::kAuto;
  double rk4_step = 0.004;   ///< fixed RK4 step; Δt_out must be a multiple of it [s]
  double dense_step = 0.03;  ///< rk4_dense step; divides the horizon [s]
  /// The relative and absolute tolerances of every adaptive integrator: cvode, dopri5 and dirk
  /// (their keys keep the names simulation.cvode_rtol and cvode_atol, so that every scenario file
  /// reads as before) [-], [state units, all states].
  double rtol = 1e-8;
  double atol = 1e-10;
  CvodeMethod cvode_method = CvodeMethod::kAdams;
  JacobianKind cvode_jacobian = JacobianKind::kAutodiff;
  LinearSolverKind cvode_linear_solver = LinearSolverKind::kAuto;
  /// The tolerances `integrator: auto` gives CVODE BDF on the physical coupling (the stiff path;
  /// docs/physical.md has the measurement that chose them) [-], [state units].
  double stiff_rtol = 1e-5;
  double stiff_atol = 1e-7;
  int stiff_max_order =
      4;  ///< the BDF order limit there (lightly damped modes favour 4 over 5) [-]
  /// The RK4 step on the physical coupling, where rk4_step (the paper coupling's) would be
  /// unstable; divides Δt_out [s].
  double stiff_rk4_step = 0.001;
  StiffMethod stiff_method = StiffMethod::kExplicit;
  /// h ρ of the explicit stiff path: its step times the fastest mode's rate (RK4 is stable up to
  /// about 2.8 on the real axis and on the imaginary one) [-].
  double stiff_step_factor = 2.0;
  /// The smallest step the explicit stiff path takes; a faster system goes to BDF [s].
  double stiff_min_step = 0.001;
  int cvode_max_order = 12;      ///< CVODE maximum order, 1–12 (BDF uses at most 5) [-]
  int cvode_max_steps = 100000;  ///< CVODE internal steps allowed between two output samples [-]
  Coupling coupling = Coupling::kPaper;
  double divergence_angle = 1.4;         ///< |φ| or |θ| at which a run diverges [rad]
  double divergence_half_width = 500.0;  ///< a position beyond ±this on any axis diverges [m]
  double divergence_tilt = 1.4;          ///< physical: the beam's tilt from horizontal [rad]
  double divergence_stretch = 0.5;       ///< physical: a grip's stretch [m]
  bool operator==(const SimulationParams&) const = default;
};

/// The scalar a run is scored by (docs/model.md §5). All are computed; this one is used for tuning.
enum class MetricKind { kPeakAbs, kRms, kIae, kFinalAbs };

/// How a point's metric over the Monte Carlo samples becomes its objective (docs/robust.md):
/// the nominal model's alone, the samples' mean, their quantile at `objective_level`, their worst,
/// or the mean of their worst (1 − level) fraction (CVaR at the level).
enum class ObjectiveKind { kNominal, kMean, kQuantile, kWorst, kCvar };

struct TuningParams {
  MetricKind metric = MetricKind::kPeakAbs;
  ObjectiveKind objective = ObjectiveKind::kNominal;
  double objective_level = 0.9;  ///< q of quantile and cvar, in (0, 1) [-]
  /// w: a run's objective is its metric + w · effort (Metrics::effort, the follower's RMS
  /// rotor-speed rate), so that a gain which wins by ever faster rotor commands loses
  /// (docs/robust.md); 0 = off [m·s/rpm].
  double effort_weight = 0.0;
  /// w_t: + w_t · the beam's peak tilt from the horizontal (Metrics::tilt) [m/rad]; 0 = off.
  double tilt_weight = 0.0;
  /// w_m: the metric's own weight in the composite objective w_m J + w_e E + w_t Θ [-].
  double metric_weight = 1.0;
  /// Constraints a gain must meet to be an optimum (docs/optimize.md, "Constraints"), on the
  /// nominal run at the point; 0 = off. The physical beam's peak tilt from the horizontal [rad].
  double constraint_max_tilt = 0.0;
  /// The follower's peak rotor-speed rate, max over its rotors and the samples of
  /// |ω_i(t_k) − ω_i(t_{k−1})| / Δt_out [rpm/s].
  double constraint_max_rotor_rate = 0.0;
  /// The least phase margin of the follower's vertical loop at hover (linear_system.hpp) [deg].
  double constraint_min_phase_margin = 0.0;
  bool operator==(const TuningParams&) const = default;
};

/// What a run must do to pass (docs/model.md §12): absolute limits set by the user, judged by
/// validate, run, the study and the robust report; the relative comparison with the per-mass
/// optimum is reported beside them as flags. max_tilt and min_progress are also run statuses
/// (tilted, stalled): such a run is no result for any command.
struct AcceptanceParams {
  /// The largest tuning metric a validated case may reach (under a robust objective, the
  /// objective over the samples): 5 % of the default 2 m beam [m, or m·s for the IAE].
  double max_error = 0.1;
  /// The largest tilt of the physical beam from the horizontal; beyond it the run ends tilted
  /// (15°) [rad].
  double max_tilt = 0.2617993877991494;
  /// The largest growth of the error's envelope at the end of the horizon: peak |Err_z| over the
  /// last quarter of the horizon over the peak of the quarter before (Metrics::growth), judged
  /// where the last quarter's peak exceeds 1 % of max_error [-].
  double max_growth = 1.25;
  /// The least share of its reference's displacement the leader must cover by the horizon, on
  /// every axis the reference moves by 10 cm or more; below it the run ends stalled [-].
  double min_progress = 0.5;
  /// The relative comparison with the per-mass optimum (flags, not the verdict): the schedule is
  /// "near the optimum" within this ratio of the optimum's metric ... [-]
  double relative_ratio = 1.2;
  /// ... or within this excess over it [m, or m·s for the IAE].
  double relative_floor = 0.002;
  bool operator==(const AcceptanceParams&) const = default;
};

/// Model error (docs/robust.md): each sample's truth differs from the design by a relative factor
/// 1 + spread·u per parameter and vehicle, u uniform in [−1, 1] or a standard normal truncated at
/// ±4. The controllers (attitude gains, hover speed, the follower's mass) keep the design values.
enum class SpreadDistribution { kUniform, kNormal };

struct UncertaintyParams {
  SpreadDistribution distribution = SpreadDistribution::kUniform;
  double thrust_constant = 0.0;      ///< kF [-]
  double drag_constant = 0.0;        ///< kM [-]
  double vehicle_mass = 0.0;         ///< mQ [-]
  double inertia = 0.0;              ///< Ixx, Iyy, Izz together [-]
  double rotor_time_constant = 0.0;  ///< τ_m [-]
  double grip_stiffness = 0.0;       ///< k_g and k_r together [-]
  double grip_damping = 0.0;         ///< c_g, c_t and c_r together [-]
  bool operator==(const UncertaintyParams&) const = default;
};

/// The follower's six-axis sensor, as its force axes are read (docs/model.md §11).
struct ForceSensorNoise {
  double noise = 0.0;      ///< σ of each axis's noise at the sensor's output [N]
  double bias = 0.0;       ///< spread of each axis's constant bias, drawn per sample [N]
  double bandwidth = 0.0;  ///< the noise's first-order bandwidth; 0: white at the hold rate [Hz]
  /// Intensity q of each axis's offset drift, a random walk from the last tare: σ after 1 s
  /// [N/√s].
  double drift = 0.0;
  bool operator==(const ForceSensorNoise&) const = default;
};

/// The follower's accelerometer (docs/model.md §11).
struct ImuNoise {
  double accel_noise = 0.0;  ///< σ of each axis's white noise, held at the hold rate [m/s²]
  double accel_bias = 0.0;   ///< spread of each axis's constant bias, drawn per sample [m/s²]
  bool operator==(const ImuNoise&) const = default;
};

/// Wind on both vehicles (and the physical beam): a mean and Dryden turbulence (docs/model.md §11).
struct WindParams {
  Axes mean = {0.0, 0.0, 0.0};         ///< mean wind velocity, world frame [m/s]
  double turbulence = 0.0;             ///< σ of each gust component [m/s]
  double scale_length = 36.6;          ///< L_u = L_v, horizontal [m]
  double scale_length_vertical = 5.0;  ///< L_w [m]
  double drag = 0.0;       ///< each vehicle's linear drag on the air-relative velocity [N·s/m]
  double beam_drag = 0.0;  ///< the physical beam's, at its centre [N·s/m]
  bool operator==(const WindParams&) const = default;
};

/// What the truth adds to the design model in each Monte Carlo sample (docs/robust.md): sensor
/// noise and bias, GPS noise, wind, and the payload mass the follower is told.
struct DisturbanceParams {
  /// The payload mass the controllers (and a schedule) are given: m̂ = m (1 + spread·u) [-].
  double mass_estimate = 0.0;
  ForceSensorNoise force_sensor;
  ImuNoise imu;
  double leader_position_noise = 0.0;  ///< σ of the leader's measured position, each axis [m]
  WindParams wind;
  bool operator==(const DisturbanceParams&) const = default;
};

/// A step of a routine, done or not.
enum class Switch { kOff, kOn };

/// The routine a crew flies before the climb (docs/model.md §13), with the sensors' own bias and
/// noise acting meanwhile: the force sensor tared on the ground with its grip unloaded, then a
/// hover of `hover` seconds with the beam attached, in which the accelerometer is tared (the true
/// acceleration is zero), the payload's mass is read from the tared static grip force
/// (m̂_P = 2 F_static / g) and the hover rotor speed is learnt. hover = 0: no routine.
struct PreflightParams {
  double hover = 0.0;  ///< T_h, the length of the hover and of the tare's average [s]
  Switch tare = Switch::kOn;
  Switch mass_from_force = Switch::kOn;
  Switch hover_thrust = Switch::kOn;
  /// Fly the dimensionless loop gain G = P_Z · 2 m g / ω_h as designed: P_Z and D_Z scaled by the
  /// learnt ω̂_h over the design's ω_h (needs hover_thrust).
  Switch gain_scaling = Switch::kOff;
  bool operator==(const PreflightParams&) const = default;
};

/// The Monte Carlo samples of each point (docs/robust.md); one sample and no spread is the nominal
/// run alone.
struct MonteCarloParams {
  int samples = 1;  ///< N [-]
  int seed = 1;     ///< the generator's key with the sample index [-]
  bool operator==(const MonteCarloParams&) const = default;
};

/// The whole scenario. Default-constructed, it is the embedded paper scenario.
/// The defaults of the settings registered parts declare (composition.cpp), in their slots.
std::array<double, 64> RegisteredSettingDefaults();

/// The settings of the parts registered outside the library (compose.hpp: a follower law's own
/// constants, keys "follower.<law>.<setting>"), each part's a contiguous range of slots given at
/// its registration; the library's own parts keep their fields above. Each value starts at its
/// setting's default.
struct PartSettings {
  static constexpr std::size_t kCapacity = 64;
  std::array<double, kCapacity> values = RegisteredSettingDefaults();
  bool operator==(const PartSettings&) const = default;
};

struct Scenario {
  double gravity = 9.81;  ///< g [m/s²]
  VehicleParams vehicle;
  PayloadParams payload;
  AttitudeParams attitude;
  ManoeuvreParams manoeuvre;
  LeaderParams leader;
  FollowerParams follower;
  GripParams grip;
  SimulationParams simulation;
  TuningParams tuning;
  AcceptanceParams acceptance;
  UncertaintyParams uncertainty;
  DisturbanceParams disturbance;
  PreflightParams preflight;
  MonteCarloParams monte_carlo;
  PartSettings parts;  ///< registered parts' own settings

  bool operator==(const Scenario&) const = default;
};

/// Checks every field against its valid range and the cross-field rules (steps dividing the
/// horizon, steps smaller than the horizon). Ok when valid, otherwise invalid with one line naming
/// the field (by its schema key) and the bound it violates.
Status Validate(const Scenario& scenario);

/// Whether the scenario's samples carry noise held over each output interval: force sensor, IMU or
/// leader position noise, or turbulence (docs/model.md §11).
bool HasHeldNoise(const Scenario& scenario);
/// Whether a run of the scenario holds inputs over each output interval: held noise, or a logged
/// manoeuvre's reference (docs/model.md §3, §11). Such runs integrate with RK4 on the samples.
bool HasHeldInputs(const Scenario& scenario);
/// Whether they fly in a wind: a mean or turbulence.
bool HasWind(const Scenario& scenario);

/// The highest rotor speed of the physical coupling when vehicle.rotor_max is 0: with the default
/// kF = 1.4e-7 N/rpm², 14 N a rotor, a thrust-to-weight of 1.6 for a 1 kg vehicle carrying half of
/// a 5 kg beam (docs/model.md §10) [rpm].
inline constexpr double kPhysicalRotorMax = 10000.0;

/// The rotor-speed bounds a scenario's vehicles fly with (docs/model.md §10): on when
/// vehicle.rotor_max > 0, or on the physical coupling, whose default upper bound is
/// kPhysicalRotorMax. Without bounds a rotor command is still floored at 0.
struct RotorBoundsInfo {
  bool on = false;
  double min = 0.0, max = 0.0;  ///< [rpm], when on
};
RotorBoundsInfo RotorBounds(const Scenario& scenario);

/// The lightest payload the physical coupling accepts: below it the beam's dynamics degenerate
/// (docs/model.md §9) [kg].
inline constexpr double kMinPhysicalPayload = 0.1;

/// Names used in files and on the command line.
const char* ToString(IntegratorKind kind);
const char* ToString(MetricKind kind);
const char* ToString(Coupling coupling);
const char* ToString(SensorKind kind);
const char* ToString(FollowerLawKind kind);
const char* ToString(AttitudeGainMode mode);
const char* ToString(CvodeMethod method);
const char* ToString(StiffMethod method);
const char* ToString(JacobianKind kind);
const char* ToString(LinearSolverKind kind);
const char* ToString(ObjectiveKind kind);
/// The objective as figures and reports name it: "nominal", "mean", "quantile 0.95", "cvar 0.9".
std::string ObjectiveLabel(const TuningParams& tuning);
const char* ToString(GripKind kind);
const char* ToString(AxisSet set);

}  // namespace tandemtune
