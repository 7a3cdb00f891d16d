#include "tandemtune/core/scenario_schema.hpp"

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/run_numerics.hpp"
#include "tandemtune/core/text.hpp"

namespace tandemtune {
namespace {

constexpr std::string_view kSensors[] = {"force_imu"};
constexpr std::string_view kAxisSets[] = {"x", "y", "z", "xy", "xz", "yz", "xyz"};
constexpr std::string_view kGripKinds[] = {"pin", "rigid"};
constexpr std::string_view kJacobians[] = {"autodiff", "differences"};
constexpr std::string_view kLinearSolvers[] = {"auto", "sparse", "dense"};
constexpr std::string_view kObjectives[] = {"nominal", "mean", "quantile", "worst", "cvar"};
constexpr std::string_view kDistributions[] = {"uniform", "normal"};
constexpr std::string_view kMetrics[] = {"peak_abs", "rms", "iae", "final_abs"};
constexpr std::string_view kGainModes[] = {"designed", "explicit"};
constexpr std::string_view kCvodeMethods[] = {"adams", "bdf"};
constexpr std::string_view kStiffMethods[] = {"explicit", "bdf"};
constexpr std::string_view kSwitches[] = {"off", "on"};
constexpr std::string_view kManoeuvres[] = {"step", "logged"};

// A real parameter bound to a Scenario field. Bounds: [lo, hi], open where lo_open / hi_open.
#define TT_REAL(KEY, FIELD, UNIT, LO, LO_OPEN, HI, HI_OPEN, DESC)    \
  ParameterInfo {                                                    \
    KEY, UNIT, DESC, ParamType::kReal, LO, HI, LO_OPEN, HI_OPEN, {}, \
        [](const Scenario& s) -> double { return s.FIELD; },         \
        [](Scenario& s, double v) { s.FIELD = v; }                   \
  }
#define TT_INTEGER(KEY, FIELD, LO, HI, DESC)                                      \
  ParameterInfo {                                                                 \
    KEY, "-", DESC, ParamType::kInteger, LO, HI, false, false, {},                \
        [](const Scenario& s) -> double { return static_cast<double>(s.FIELD); }, \
        [](Scenario& s, double v) { s.FIELD = static_cast<int>(v); }              \
  }
#define TT_CHOICE(KEY, FIELD, ENUM, NAMES, DESC)                                               \
  ParameterInfo {                                                                              \
    KEY, "", DESC, ParamType::kChoice, 0.0, double(std::size(NAMES) - 1), false, false, NAMES, \
        [](const Scenario& s) -> double { return static_cast<double>(s.FIELD); },              \
        [](Scenario& s, double v) { s.FIELD = static_cast<ENUM>(static_cast<int>(v)); }        \
  }

// A choice whose names a list of the library gives: the parts of one kind (composition.hpp),
// the integrators (run_numerics.hpp).
#define TT_LIST_CHOICE(KEY, FIELD, ENUM, NAMES_OF, DESC)                                          \
  ParameterInfo {                                                                                 \
    KEY, "", DESC, ParamType::kChoice, 0.0, 0.0, false, false, {},                                \
        [](const Scenario& s) -> double { return static_cast<double>(s.FIELD); },                 \
        [](Scenario& s, double v) { s.FIELD = static_cast<ENUM>(static_cast<int>(v)); }, NAMES_OF \
  }

const std::array kParameters = {
    // docs/model.md §2: the vehicles.
    TT_REAL("gravity", gravity, "m/s^2", 0.5, false, 50.0, false, "g, gravitational acceleration"),
    TT_REAL("vehicle.mass", vehicle.mass, "kg", 0.02, false, 200.0, false,
            "mQ, mass of each quadrotor"),
    TT_REAL("vehicle.thrust_constant", vehicle.thrust_constant, "N/rpm^2", 1e-11, false, 1e-4,
            false, "kF, rotor thrust F_i = kF w_i^2"),
    TT_REAL("vehicle.drag_constant", vehicle.drag_constant, "N*m/rpm^2", 1e-13, false, 1e-5, false,
            "kM, rotor drag torque M_i = kM w_i^2"),
    TT_REAL("vehicle.arm_length", vehicle.arm_length, "m", 0.01, false, 5.0, false,
            "l, arm length"),
    TT_REAL("vehicle.inertia.x", vehicle.inertia[0], "kg*m^2", 1e-6, false, 1e3, false, "Ixx"),
    TT_REAL("vehicle.inertia.y", vehicle.inertia[1], "kg*m^2", 1e-6, false, 1e3, false, "Iyy"),
    TT_REAL("vehicle.inertia.z", vehicle.inertia[2], "kg*m^2", 1e-6, false, 1e3, false, "Izz"),
    TT_REAL("vehicle.rotor_time_constant", vehicle.rotor_time_constant, "s", 1e-4, false, 2.0,
            false, "tau_m, first-order lag of the rotor speeds"),
    TT_REAL("vehicle.rotor_min", vehicle.rotor_min, "rpm", 0.0, false, 1e6, false,
            "lowest rotor speed the mixer commands, where the rotors are bounded"),
    TT_REAL("vehicle.rotor_max", vehicle.rotor_max, "rpm", 0.0, false, 1e6, false,
            "highest rotor speed the mixer commands; 0 = the coupling's default: none on "
            "paper, 10000 on physical"),
    TT_REAL("payload.mass", payload.mass, "kg", 0.0, false, 200.0, false,
            "mP, beam mass; each vehicle carries half"),
    TT_REAL("payload.beam_length", payload.beam_length, "m", 0.1, false, 100.0, false,
            "L_b; the follower starts at (-L_b, 0, 0)"),
    TT_REAL("payload.radius", payload.radius, "m", 1e-4, false, 5.0, false,
            "r_b, radius of the beam as a thin cylinder (physical coupling)"),
    // docs/model.md §2: inner attitude loop (eq. 6).
    TT_REAL("attitude.omega_roll_pitch", attitude.omega_roll_pitch, "rad/s", 0.01, false, 1e3,
            false, "w_a, designed roll/pitch bandwidth"),
    TT_REAL("attitude.zeta_roll_pitch", attitude.zeta_roll_pitch, "-", 0.01, false, 100.0, false,
            "zeta_a, designed roll/pitch damping ratio"),
    TT_REAL("attitude.omega_yaw", attitude.omega_yaw, "rad/s", 0.01, false, 1e3, false,
            "w_psi, designed yaw bandwidth"),
    TT_REAL("attitude.zeta_yaw", attitude.zeta_yaw, "-", 0.01, false, 100.0, false,
            "designed yaw damping ratio"),
    TT_CHOICE("attitude.gains", attitude.gain_mode, AttitudeGainMode, kGainModes,
              "designed from the plant (follow the mass) or the explicit gains below"),
    TT_REAL("attitude.explicit.kp_roll", attitude.explicit_gains.kp_roll, "rpm/rad", 0.0, false,
            1e9, false, "kP_phi when gains = explicit"),
    TT_REAL("attitude.explicit.kd_roll", attitude.explicit_gains.kd_roll, "rpm*s/rad", 0.0, false,
            1e9, false, "kD_phi when gains = explicit"),
    TT_REAL("attitude.explicit.kp_pitch", attitude.explicit_gains.kp_pitch, "rpm/rad", 0.0, false,
            1e9, false, "kP_theta when gains = explicit"),
    TT_REAL("attitude.explicit.kd_pitch", attitude.explicit_gains.kd_pitch, "rpm*s/rad", 0.0, false,
            1e9, false, "kD_theta when gains = explicit"),
    TT_REAL("attitude.explicit.kp_yaw", attitude.explicit_gains.kp_yaw, "rpm/rad", 0.0, false, 1e9,
            false, "kP_psi when gains = explicit"),
    TT_REAL("attitude.explicit.kd_yaw", attitude.explicit_gains.kd_yaw, "rpm*s/rad", 0.0, false,
            1e9, false, "kD_psi when gains = explicit"),
    // docs/model.md §3: manoeuvre and leader.
    TT_CHOICE("manoeuvre.kind", manoeuvre.kind, ManoeuvreKind, kManoeuvres,
              "step: the target stepped at t = 0; logged: the reference of manoeuvre.log"),
    TT_REAL("manoeuvre.target.x", manoeuvre.target[0], "m", -400.0, false, 400.0, false,
            "leader target x, stepped at t = 0"),
    TT_REAL("manoeuvre.target.y", manoeuvre.target[1], "m", -400.0, false, 400.0, false,
            "leader target y"),
    TT_REAL("manoeuvre.target.z", manoeuvre.target[2], "m", -400.0, false, 400.0, false,
            "leader target z (up)"),
    TT_REAL("manoeuvre.shaping_omega", manoeuvre.shaping_omega, "rad/s", 1e-3, false, 1e3, false,
            "w_n of the second-order shaping filter"),
    TT_REAL("manoeuvre.shaping_zeta", manoeuvre.shaping_zeta, "-", 0.01, false, 100.0, false,
            "zeta of the shaping filter"),
    TT_REAL(
        "manoeuvre.log_start", manoeuvre.log_start, "s", 0.0, false, 1e7, false,
        "the flight log's time at the run's t = 0 (a logged manoeuvre's, a time-series target's)"),
    TT_REAL("leader.kp.x", leader.kp[0], "1/s^2", 0.0, false, 1e4, false,
            "leader position gain kP_x (eq. 2)"),
    TT_REAL("leader.kp.y", leader.kp[1], "1/s^2", 0.0, false, 1e4, false,
            "leader position gain kP_y"),
    TT_REAL("leader.kp.z", leader.kp[2], "1/s^2", 0.0, false, 1e4, false,
            "leader position gain kP_z"),
    TT_REAL("leader.kd.x", leader.kd[0], "1/s", 0.0, false, 1e4, false,
            "leader velocity gain kD_x"),
    TT_REAL("leader.kd.y", leader.kd[1], "1/s", 0.0, false, 1e4, false,
            "leader velocity gain kD_y"),
    TT_REAL("leader.kd.z", leader.kd[2], "1/s", 0.0, false, 1e4, false,
            "leader velocity gain kD_z"),
    // docs/model.md §4: follower admittance.
    TT_CHOICE("follower.sensor", follower.sensor, SensorKind, kSensors,
              "what the follower measures: force_imu (grip force, filtered IMU acceleration; "
              "physical: the six-axis grip sensor and the beam's direction at the grip)"),
    TT_LIST_CHOICE(
        "follower.law", follower.law, FollowerLawKind, &FollowerLawNames,
        "force: the admittance law on the measured force; far_end: contact motion rebuilt "
        "from the beam's far end (physical only); position: a benchmark told the leader's "
        "position; far_end_integral: far_end with integral action on the beam's height error "
        "(physical only); force_washout: the force law with a washout on the dead-reckoned "
        "contact motion"),
    TT_CHOICE("follower.far_end_axes", follower.far_end_axes, AxisSet, kAxisSets,
              "the axes in which far_end rebuilds the contact motion from the beam"),
    TT_REAL("follower.virtual_mass.x", follower.virtual_mass[0], "kg", 0.0, false, 1e4, false,
            "m_v, x axis"),
    TT_REAL("follower.virtual_mass.y", follower.virtual_mass[1], "kg", 0.0, false, 1e4, false,
            "m_v, y axis"),
    TT_REAL("follower.virtual_mass.z", follower.virtual_mass[2], "kg", 0.0, false, 1e4, false,
            "m_v, z axis"),
    TT_REAL("follower.damping.x", follower.damping[0], "N*s/m", 0.0, false, 1e6, false,
            "c, x axis"),
    TT_REAL("follower.damping.y", follower.damping[1], "N*s/m", 0.0, false, 1e6, false,
            "c, y axis"),
    TT_REAL("follower.damping.z", follower.damping[2], "N*s/m", 0.0, false, 1e6, false,
            "c, z axis"),
    TT_REAL("follower.stiffness.x", follower.stiffness[0], "N/m", 0.0, false, 1e6, false,
            "K, x axis"),
    TT_REAL("follower.stiffness.y", follower.stiffness[1], "N/m", 0.0, false, 1e6, false,
            "K, y axis"),
    TT_REAL("follower.stiffness.z", follower.stiffness[2], "N/m", 0.0, false, 1e6, false,
            "K, z axis"),
    TT_REAL("follower.accel_filter_rate", follower.accel_filter_rate, "1/s", 1e-3, false, 1e5,
            false, "N_a, bandwidth of the IMU acceleration filter"),
    TT_REAL("follower.derivative_filter_rate", follower.derivative_filter_rate, "1/s", 1e-3, false,
            1e5, false, "N, filter rate of the derivative of e"),
    TT_REAL("follower.p_x", follower.p_x, "rad*kg/N", 0.0, false, 1e3, false, "P_x = p_x / m"),
    TT_REAL("follower.p_y", follower.p_y, "rad*kg/N", 0.0, false, 1e3, false, "P_y = p_y / m"),
    TT_REAL("follower.d_x", follower.d_x, "rad*s*kg/N", 0.0, false, 1e3, false, "D_x = d_x / m"),
    TT_REAL("follower.d_y", follower.d_y, "rad*s*kg/N", 0.0, false, 1e3, false, "D_y = d_y / m"),
    TT_REAL("follower.p_z", follower.p_z, "rpm/N", 0.0, true, 1e9, false,
            "P_Z, the tuned vertical gain"),
    TT_REAL("follower.d_z", follower.d_z, "rpm*s/N", 0.0, false, 1e6, false, "D_Z"),
    // docs/model.md §9: the grips of the physical coupling.
    TT_CHOICE("grip.kind", grip.kind, GripKind, kGripKinds,
              "pin (no moment) or rigid (also a moment) grips"),
    TT_REAL("grip.stiffness", grip.stiffness, "N/m", 0.0, true, 1e7, false,
            "k_g, translational grip stiffness"),
    TT_REAL("grip.damping", grip.damping, "N*s/m", 0.0, false, 1e5, false,
            "c_g, translational grip damping"),
    TT_REAL("grip.twist_damping", grip.twist_damping, "N*m*s/rad", 0.0, false, 1e3, false,
            "c_t, pin grip damping of the beam's spin about its axis"),
    TT_REAL("grip.rot_stiffness", grip.rot_stiffness, "N*m/rad", 0.0, false, 1e6, false,
            "k_r, rigid grip rotational stiffness"),
    TT_REAL("grip.rot_damping", grip.rot_damping, "N*m*s/rad", 0.0, false, 1e4, false,
            "c_r, rigid grip rotational damping"),
    // docs/model.md §5: numerics.
    TT_REAL("simulation.horizon", simulation.horizon, "s", 0.0, true, 86400.0, false,
            "T, simulated time"),
    TT_REAL("simulation.output_step", simulation.output_step, "s", 1e-9, false, 100.0, false,
            "output and metric sampling period; divides the horizon"),
    TT_LIST_CHOICE(
        "simulation.integrator", simulation.integrator, IntegratorKind, &IntegratorNames,
        "auto (rk4_dense for paper; for physical, stiff_method), rk4_dense (RK4 with dense "
        "output), rk4 (step divides the output step), SUNDIALS cvode, dp5 (Dormand-Prince "
        "at dense_step), dopri5 (the adaptive pair at cvode_rtol) or dirk (ARKODE's "
        "implicit RK at cvode_rtol)"),
    TT_REAL("simulation.rk4_step", simulation.rk4_step, "s", 1e-12, false, 100.0, false,
            "RK4 step; divides the output step"),
    TT_REAL("simulation.dense_step", simulation.dense_step, "s", 1e-12, false, 100.0, false,
            "rk4_dense step; divides the horizon"),
    TT_REAL("simulation.cvode_rtol", simulation.rtol, "-", 1e-14, false, 0.1, false,
            "CVODE relative tolerance"),
    TT_REAL("simulation.cvode_atol", simulation.atol, "state units", 1e-16, false, 1.0, false,
            "CVODE absolute tolerance, every state"),
    TT_CHOICE("simulation.cvode_method", simulation.cvode_method, CvodeMethod, kCvodeMethods,
              "CVODE method: adams (fixed-point iteration) or bdf (Newton, for stiff systems)"),
    TT_REAL("simulation.stiff_rtol", simulation.stiff_rtol, "-", 1e-14, false, 0.1, false,
            "relative tolerance of CVODE BDF when integrator = auto on the physical coupling"),
    TT_REAL("simulation.stiff_atol", simulation.stiff_atol, "state units", 1e-16, false, 1.0, false,
            "absolute tolerance of CVODE BDF when integrator = auto on the physical coupling"),
    TT_INTEGER("simulation.stiff_max_order", simulation.stiff_max_order, 1.0, 5.0,
               "BDF order limit when integrator = auto on the physical coupling"),
    TT_REAL("simulation.stiff_rk4_step", simulation.stiff_rk4_step, "s", 1e-12, false, 100.0, false,
            "RK4 step on the physical coupling (rk4_step is the paper coupling's); divides the "
            "output step"),
    TT_CHOICE("simulation.stiff_method", simulation.stiff_method, StiffMethod, kStiffMethods,
              "integrator = auto on the physical coupling: explicit (rk4_dense in SIMD batches at "
              "stiff_step_factor over the fastest mode's rate, BDF below stiff_min_step) or bdf"),
    TT_REAL("simulation.stiff_step_factor", simulation.stiff_step_factor, "-", 0.0, true, 2.5,
            false, "the explicit stiff path's step times the fastest mode's rate (RK4: < 2.8)"),
    TT_REAL("simulation.stiff_min_step", simulation.stiff_min_step, "s", 1e-12, false, 100.0, false,
            "the smallest step of the explicit stiff path; below it, BDF"),
    TT_CHOICE("simulation.cvode_jacobian", simulation.cvode_jacobian, JacobianKind, kJacobians,
              "the BDF Newton iteration's Jacobian: autodiff (exact) or differences (CVODE's "
              "difference quotients)"),
    TT_CHOICE(
        "simulation.cvode_linear_solver", simulation.cvode_linear_solver, LinearSolverKind,
        kLinearSolvers,
        "the BDF Newton iteration's linear solver: sparse (KLU, needs the autodiff Jacobian), "
        "dense (Eigen's LU), or auto (sparse with autodiff, dense with differences)"),
    TT_INTEGER("simulation.cvode_max_order", simulation.cvode_max_order, 1.0, 12.0,
               "CVODE maximum order (BDF uses at most 5)"),
    TT_INTEGER("simulation.cvode_max_steps", simulation.cvode_max_steps, 1.0, 1e9,
               "CVODE internal steps allowed between two output samples"),
    TT_LIST_CHOICE("simulation.coupling", simulation.coupling, Coupling, &CouplingNames,
                   "paper (the vehicles never touch) or physical (a rigid beam held by two grips)"),
    TT_REAL("simulation.divergence_angle", simulation.divergence_angle, "rad", 0.0, true,
            1.5707963267948966, true, "|roll| or |pitch| at which a run diverges"),
    TT_REAL("simulation.divergence_half_width", simulation.divergence_half_width, "m", 1e-3, false,
            1e6, false, "a position beyond +-this on any axis diverges"),
    TT_REAL("simulation.divergence_tilt", simulation.divergence_tilt, "rad", 0.0, true,
            1.5707963267948966, false, "physical: the beam's tilt from horizontal that diverges"),
    TT_REAL("simulation.divergence_stretch", simulation.divergence_stretch, "m", 1e-4, false, 100.0,
            false, "physical: a grip's stretch that diverges"),
    TT_CHOICE("tuning.metric", tuning.metric, MetricKind, kMetrics,
              "figure of merit of a run: peak |Err_z|, RMS, IAE or |final Err_z|"),
    TT_CHOICE("tuning.objective", tuning.objective, ObjectiveKind, kObjectives,
              "a point's objective over its Monte Carlo samples: nominal (the nominal model's "
              "metric), mean, quantile (at objective_level), worst, or cvar (the mean of the worst "
              "1 - objective_level)"),
    TT_REAL("tuning.objective_level", tuning.objective_level, "-", 0.0, true, 1.0, true,
            "q of the quantile and cvar objectives"),
    TT_REAL("tuning.effort_weight", tuning.effort_weight, "m*s/rpm", 0.0, false, 1e6, false,
            "w: a run's objective is its metric + w * the follower's RMS rotor-speed rate "
            "[rpm/s]; 0 = off"),
    TT_REAL("tuning.tilt_weight", tuning.tilt_weight, "m/rad", 0.0, false, 1e6, false,
            "w_t: a run's objective gains w_t * the beam's peak tilt from the horizontal "
            "[rad]; 0 = off"),
    TT_REAL("tuning.metric_weight", tuning.metric_weight, "-", 0.0, false, 1e6, false,
            "w_m: the weight of tuning.metric in the objective w_m J + w_e E + w_t tilt"),
    TT_REAL("tuning.constraint.max_tilt", tuning.constraint_max_tilt, "rad", 0.0, false,
            1.5707963267948966, true,
            "a tuned gain's largest peak tilt of the physical beam from the horizontal (nominal "
            "run); 0 = off"),
    TT_REAL("tuning.constraint.max_rotor_rate", tuning.constraint_max_rotor_rate, "rpm/s", 0.0,
            false, 1e9, false,
            "a tuned gain's largest rotor-speed rate of the follower, over its rotors and the "
            "output samples (nominal run); 0 = off"),
    TT_REAL("tuning.constraint.min_phase_margin", tuning.constraint_min_phase_margin, "deg", 0.0,
            false, 180.0, true,
            "a tuned gain's least phase margin of the follower's vertical loop (follower_z) at "
            "hover; 0 = off"),
    // docs/model.md §12: acceptance, set by the user.
    TT_REAL("acceptance.max_error", acceptance.max_error, "m", 0.0, true, 1e3, false,
            "the largest tuning metric (a robust objective: over the samples) a validated case "
            "may reach [m, or m*s for the IAE]"),
    TT_REAL("acceptance.max_tilt", acceptance.max_tilt, "rad", 0.0, true, 1.5707963267948966, true,
            "physical: the largest tilt of the beam from the horizontal; beyond it a run "
            "ends tilted"),
    TT_REAL("acceptance.max_growth", acceptance.max_growth, "-", 1.0, false, 1e6, false,
            "the largest growth of the error's envelope: peak |Err_z| of the horizon's last "
            "quarter over the quarter before's"),
    TT_REAL("acceptance.min_progress", acceptance.min_progress, "-", 0.0, false, 1.0, false,
            "the least share of its reference's displacement the leader must cover by the "
            "horizon; below it a run ends stalled"),
    TT_REAL("acceptance.relative_ratio", acceptance.relative_ratio, "-", 1.0, false, 1e3, false,
            "the schedule is flagged near the per-mass optimum within this ratio of its metric"),
    TT_REAL("acceptance.relative_floor", acceptance.relative_floor, "m", 0.0, false, 1e3, false,
            "... or within this excess over it [m, or m*s for the IAE]"),
    // docs/robust.md: model error, a wrong mass estimate, the samples.
    TT_CHOICE("uncertainty.distribution", uncertainty.distribution, SpreadDistribution,
              kDistributions,
              "each spread's distribution: uniform in [-spread, spread], or normal with sigma = "
              "spread truncated at 4 sigma"),
    TT_REAL("uncertainty.thrust_constant", uncertainty.thrust_constant, "-", 0.0, false, 0.25,
            false, "relative spread of the true kF about the design's, per vehicle"),
    TT_REAL("uncertainty.drag_constant", uncertainty.drag_constant, "-", 0.0, false, 0.25, false,
            "relative spread of the true kM, per vehicle"),
    TT_REAL("uncertainty.vehicle_mass", uncertainty.vehicle_mass, "-", 0.0, false, 0.25, false,
            "relative spread of the true mQ, per vehicle"),
    TT_REAL("uncertainty.inertia", uncertainty.inertia, "-", 0.0, false, 0.25, false,
            "relative spread of the true inertia (all three axes by one factor), per vehicle"),
    TT_REAL("uncertainty.rotor_time_constant", uncertainty.rotor_time_constant, "-", 0.0, false,
            0.25, false, "relative spread of the true rotor time constant, per vehicle"),
    TT_REAL("uncertainty.grip_stiffness", uncertainty.grip_stiffness, "-", 0.0, false, 0.25, false,
            "relative spread of the true grip stiffnesses k_g and k_r (physical coupling)"),
    TT_REAL("uncertainty.grip_damping", uncertainty.grip_damping, "-", 0.0, false, 0.25, false,
            "relative spread of the true grip dampings c_g, c_t and c_r (physical coupling)"),
    TT_REAL("disturbance.mass_estimate", disturbance.mass_estimate, "-", 0.0, false, 0.25, false,
            "relative spread of the payload mass the controllers and the schedule are given"),
    TT_REAL("disturbance.force_sensor.noise", disturbance.force_sensor.noise, "N", 0.0, false,
            100.0, false, "sigma of the grip force sensor's noise on each axis, at its output"),
    TT_REAL("disturbance.force_sensor.bias", disturbance.force_sensor.bias, "N", 0.0, false, 100.0,
            false, "spread of each force axis's constant bias, drawn per sample"),
    TT_REAL("disturbance.force_sensor.bandwidth", disturbance.force_sensor.bandwidth, "Hz", 0.0,
            false, 1e6, false,
            "first-order bandwidth of the force noise (0: white at the hold rate)"),
    TT_REAL(
        "disturbance.force_sensor.drift", disturbance.force_sensor.drift, "N/sqrt(s)", 0.0, false,
        100.0, false,
        "each force axis's offset drift, a random walk from the last tare: its sigma after 1 s"),
    TT_REAL("disturbance.imu.accel_noise", disturbance.imu.accel_noise, "m/s^2", 0.0, false, 50.0,
            false, "sigma of the accelerometer's white noise on each axis, held at the hold rate"),
    TT_REAL("disturbance.imu.accel_bias", disturbance.imu.accel_bias, "m/s^2", 0.0, false, 50.0,
            false, "spread of each accelerometer axis's constant bias, drawn per sample"),
    TT_REAL("disturbance.leader_position_noise", disturbance.leader_position_noise, "m", 0.0, false,
            10.0, false, "sigma of the leader's measured position (GPS-like) on each axis"),
    TT_REAL("disturbance.wind.mean.x", disturbance.wind.mean[0], "m/s", -50.0, false, 50.0, false,
            "mean wind, x"),
    TT_REAL("disturbance.wind.mean.y", disturbance.wind.mean[1], "m/s", -50.0, false, 50.0, false,
            "mean wind, y"),
    TT_REAL("disturbance.wind.mean.z", disturbance.wind.mean[2], "m/s", -50.0, false, 50.0, false,
            "mean wind, z"),
    TT_REAL("disturbance.wind.turbulence", disturbance.wind.turbulence, "m/s", 0.0, false, 20.0,
            false, "sigma of each Dryden gust component"),
    TT_REAL("disturbance.wind.scale_length", disturbance.wind.scale_length, "m", 0.1, false, 1e4,
            false, "Dryden scale length L_u = L_v of the horizontal gusts"),
    TT_REAL("disturbance.wind.scale_length_vertical", disturbance.wind.scale_length_vertical, "m",
            0.1, false, 1e4, false, "Dryden scale length L_w of the vertical gust"),
    TT_REAL("disturbance.wind.drag", disturbance.wind.drag, "N*s/m", 0.0, false, 100.0, false,
            "each vehicle's linear drag on its air-relative velocity (acts only with a wind)"),
    TT_REAL("disturbance.wind.beam_drag", disturbance.wind.beam_drag, "N*s/m", 0.0, false, 100.0,
            false, "the physical beam's linear drag at its centre (acts only with a wind)"),
    // docs/model.md §13: the pre-flight routine.
    TT_REAL("preflight.hover", preflight.hover, "s", 0.0, false, 600.0, false,
            "T_h, the hover before the climb (and the tare's average); 0 = no pre-flight routine"),
    TT_CHOICE("preflight.tare", preflight.tare, Switch, kSwitches,
              "tare the force sensor on the ground (grip unloaded) and the accelerometer in the "
              "hover: their constant biases vanish, their noise's average over T_h remains"),
    TT_CHOICE(
        "preflight.mass_from_force", preflight.mass_from_force, Switch, kSwitches,
        "read the payload mass from the static grip force in the hover, m = 2 F / g, in place "
        "of the mass the follower is told (physical coupling)"),
    TT_CHOICE("preflight.hover_thrust", preflight.hover_thrust, Switch, kSwitches,
              "learn the follower's hover rotor speed in the hover and trim at it (absorbs kF and "
              "mass errors)"),
    TT_CHOICE("preflight.gain_scaling", preflight.gain_scaling, Switch, kSwitches,
              "fly the dimensionless gain G = P_Z 2 m g / omega_h: scale P_Z and D_Z by the learnt "
              "hover speed over the design's (needs hover_thrust)"),
    TT_INTEGER("monte_carlo.samples", monte_carlo.samples, 1.0, 100000.0,
               "Monte Carlo samples per point (1 with no spread: the nominal run alone)"),
    TT_INTEGER("monte_carlo.seed", monte_carlo.seed, 0.0, 2147483647.0,
               "the samples' generator key: the same seed gives the same samples"),
};

#undef TT_REAL
#undef TT_INTEGER
#undef TT_CHOICE

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// The names of an enum's values are the schema's choices, so files and messages agree: a fixed
// array here or a list the library gives, all of string literals (so data() ends in a NUL).
template <class Enum>
const char* EnumName(Enum value, std::span<const std::string_view> names) {
  const auto index = static_cast<std::size_t>(value);
  return index < names.size() ? names[index].data() : "?";
}

}  // namespace

const char* ToString(IntegratorKind kind) {
  return EnumName(kind, IntegratorNames());
}
const char* ToString(MetricKind kind) {
  return EnumName(kind, kMetrics);
}
const char* ToString(Coupling coupling) {
  return EnumName(coupling, CouplingNames());
}
const char* ToString(SensorKind kind) {
  return EnumName(kind, kSensors);
}
const char* ToString(FollowerLawKind kind) {
  return EnumName(kind, FollowerLawNames());
}
const char* ToString(AttitudeGainMode mode) {
  return EnumName(mode, kGainModes);
}
const char* ToString(CvodeMethod method) {
  return EnumName(method, kCvodeMethods);
}

const char* ToString(StiffMethod method) {
  return EnumName(method, kStiffMethods);
}
const char* ToString(JacobianKind kind) {
  return EnumName(kind, kJacobians);
}
const char* ToString(ObjectiveKind kind) {
  return EnumName(kind, kObjectives);
}
std::string ObjectiveLabel(const TuningParams& t) {
  const bool level = t.objective == ObjectiveKind::kQuantile || t.objective == ObjectiveKind::kCvar;
  return level ? fmt::format("{} {}", ToString(t.objective), t.objective_level)
               : std::string(ToString(t.objective));
}
const char* ToString(LinearSolverKind kind) {
  return EnumName(kind, kLinearSolvers);
}
const char* ToString(GripKind kind) {
  return EnumName(kind, kGripKinds);
}
const char* ToString(AxisSet set) {
  return EnumName(set, kAxisSets);
}

namespace {

// The library's rows and those registered parts add, in one table that never moves.
struct ParameterTable {
  static constexpr std::size_t kAdded = 64;
  std::array<ParameterInfo, std::size(kParameters) + kAdded> rows{};
  std::size_t size = 0;
  ParameterTable() {
    for (const ParameterInfo& p : kParameters) rows[size++] = p;
  }
};

ParameterTable& Table() {
  static ParameterTable table;
  return table;
}

}  // namespace

std::span<const ParameterInfo> ScenarioParameters() {
  const ParameterTable& t = Table();
  return {t.rows.data(), t.size};
}

void AddScenarioParameter(const ParameterInfo& info) {
  ParameterTable& t = Table();
  if (FindParameter(info.key) != nullptr || t.size == t.rows.size()) {
    throw std::logic_error(fmt::format("cannot add the scenario parameter {}", info.key));
  }
  t.rows[t.size++] = info;
}

const ParameterInfo* FindParameter(std::string_view key) {
  for (const ParameterInfo& p : ScenarioParameters()) {
    if (p.key == key) return &p;
  }
  return nullptr;
}

std::string ShortName(std::string_view key) {
  if (key == "payload.mass") return "mass";
  if (key == "follower.p_z") return "pz";
  const std::size_t dot = key.rfind('.');
  return std::string(dot == std::string_view::npos ? key : key.substr(dot + 1));
}

std::string Symbol(std::string_view key) {
  if (key == "payload.mass") return "mP";
  if (key == "follower.p_z") return "P_Z";
  return std::string(key);
}

std::string DisplayName(std::string_view key) {
  if (key == "payload.mass") return "payload mass mP";
  if (key == "follower.p_z") return "follower vertical gain P_Z";
  return std::string(key);
}

namespace {

// A bound as a reader types it: shortest round-trip digits, in powers of ten written "1e9" and
// "1e-7" beyond [1e-3, 1e5); an integer's in its digits.
std::string BoundText(double v, ParamType type) {
  const double magnitude = std::abs(v);
  if (type == ParamType::kInteger && magnitude < 9.2e18) {
    return fmt::format("{}", static_cast<long long>(v));
  }
  if (v == 0.0 || (magnitude >= 1e-3 && magnitude < 1e5)) return fmt::format("{}", v);
  for (int digits = 0; digits <= 16; ++digits) {
    std::string text = fmt::format("{:.{}e}", v, digits);
    if (std::stod(text) != v) continue;
    const std::size_t e = text.find('e');
    std::string mantissa = text.substr(0, e), exponent = text.substr(e + 1);
    const bool negative = exponent.front() == '-';
    exponent.erase(0, 1);
    exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
    return mantissa + "e" + (negative ? "-" : "") + exponent;
  }
  return fmt::format("{}", v);
}

}  // namespace

std::string RangeText(const ParameterInfo& info) {
  if (info.type == ParamType::kChoice) {
    std::string out;
    for (std::string_view c : info.Choices()) {
      if (!out.empty()) out += " | ";
      out += c;
    }
    return out;
  }
  const bool has_lower = std::isfinite(info.lower);
  const bool has_upper = std::isfinite(info.upper);
  if (has_lower && !has_upper) {
    return fmt::format("{} {}", info.lower_open ? ">" : ">=", BoundText(info.lower, info.type));
  }
  if (!has_lower && has_upper) {
    return fmt::format("{} {}", info.upper_open ? "<" : "<=", BoundText(info.upper, info.type));
  }
  if (!has_lower && !has_upper) return "any finite";
  return fmt::format("{}{}, {}{}", info.lower_open ? "(" : "[", BoundText(info.lower, info.type),
                     BoundText(info.upper, info.type), info.upper_open ? ")" : "]");
}

std::string FormatValue(const ParameterInfo& info, double value) {
  switch (info.type) {
    case ParamType::kChoice: {
      const auto index = static_cast<std::size_t>(value);
      const auto names = info.Choices();
      return index < names.size() ? std::string(names[index]) : "?";
    }
    case ParamType::kInteger:
      // Beyond what a long long holds (2^63) the cast is undefined: such a number is shown as the
      // double it is ("1e+30"), not as -9223372036854775808.
      if (std::abs(value) < 9.2e18) return fmt::format("{}", static_cast<long long>(value));
      break;
    case ParamType::kReal:
      break;
  }
  return fmt::format("{}", value);
}

Status CheckValue(const ParameterInfo& given, double value) {
  ParameterInfo info = given;
  if (info.type == ParamType::kChoice) info.upper = double(info.Choices().size()) - 1.0;
  if (!std::isfinite(value))
    return Status::Invalid(fmt::format("must be a finite number (got {})", value));
  if (info.type == ParamType::kInteger && value != std::floor(value)) {
    return Status::Invalid(fmt::format("must be a whole number (got {})", value));
  }
  const bool below = info.lower_open ? !(value > info.lower) : !(value >= info.lower);
  const bool above = info.upper_open ? !(value < info.upper) : !(value <= info.upper);
  if (below || above) {
    const std::string range = RangeText(info);
    const bool interval = range.front() == '[' || range.front() == '(';
    return Status::Invalid(fmt::format("must be {}{} (got {})", interval ? "in " : "", range,
                                       FormatValue(info, value)));
  }
  return {};
}

Status ParseValue(const ParameterInfo& info, std::string_view text, double* value) {
  text = Trim(text);
  if (info.type == ParamType::kChoice) {
    const auto names = info.Choices();
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == text) {
        *value = static_cast<double>(i);
        return {};
      }
    }
    return Status::Invalid(
        fmt::format("must be one of {} (got '{}')", RangeText(info), Echo(text)));
  }
  std::string_view digits = text;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  double parsed = 0.0;
  const char* end = digits.data() + digits.size();
  const auto [ptr, ec] = std::from_chars(digits.data(), end, parsed);
  if (digits.empty() || ec == std::errc::invalid_argument || ptr != end) {
    return Status::Invalid(
        fmt::format("expected {}, got '{}'",
                    info.type == ParamType::kInteger ? "a whole number" : "a number", Echo(text)));
  }
  if (ec == std::errc::result_out_of_range) {
    return Status::Invalid(fmt::format("'{}' is out of the range of a double", Echo(text)));
  }
  if (Status problem = CheckValue(info, parsed); !problem.ok()) return problem;
  *value = parsed;
  return {};
}

std::string SchemaMarkdown() {
  const Scenario defaults;
  std::string out =
      "| key | unit | default | valid range | meaning |\n"
      "|---|---|---|---|---|\n";
  for (const ParameterInfo& p : ScenarioParameters()) {
    std::string range = RangeText(p);
    for (std::size_t at = range.find('|'); at != std::string::npos; at = range.find('|', at + 2)) {
      range.replace(at, 1, "\\|");  // a literal bar inside a Markdown table cell
    }
    out += fmt::format("| `{}` | {} | {} | {} | {} |\n", p.key, p.unit,
                       FormatValue(p, p.get(defaults)), range, p.description);
    if (p.key == "manoeuvre.log_start") {  // the one text-valued key (scenario_yaml.cpp)
      out +=
          "| `manoeuvre.log` | path | (none) | a CSV file, relative to the working directory | "
          "kind logged: t_s, x_m, y_m, z_m [, vx_mps, vy_mps, vz_mps] of the leader's reference "
          "|\n";
    }
  }
  return out;
}

}  // namespace tandemtune
