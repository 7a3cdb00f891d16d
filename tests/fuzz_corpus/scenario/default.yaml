# tandemtune scenario. Every key is optional; the schema with units and valid ranges is
# docs/scenario.md (or `tandemtune scenario --schema`).
gravity: 9.81  # [m/s^2] g, gravitational acceleration
vehicle:
  mass: 1  # [kg] mQ, mass of each quadrotor
  thrust_constant: 1.4e-07  # [N/rpm^2] kF, rotor thrust F_i = kF w_i^2
  drag_constant: 4.6e-09  # [N*m/rpm^2] kM, rotor drag torque M_i = kM w_i^2
  arm_length: 0.21  # [m] l, arm length
  inertia:
    x: 0.15  # [kg*m^2] Ixx
    y: 0.15  # [kg*m^2] Iyy
    z: 0.22  # [kg*m^2] Izz
  rotor_time_constant: 0.03  # [s] tau_m, first-order lag of the rotor speeds
payload:
  mass: 5  # [kg] mP, beam mass; each vehicle carries half
  beam_length: 2  # [m] L_b; the follower starts at (-L_b, 0, 0)
  radius: 0.025  # [m] r_b, radius of the beam as a thin cylinder (physical coupling)
attitude:
  omega_roll_pitch: 8  # [rad/s] w_a, designed roll/pitch bandwidth
  zeta_roll_pitch: 0.9  # zeta_a, designed roll/pitch damping ratio
  omega_yaw: 4  # [rad/s] w_psi, designed yaw bandwidth
  zeta_yaw: 1  # designed yaw damping ratio
  gains: designed  # designed from the plant (follow the mass) or the explicit gains below
  explicit:
    kp_roll: 0  # [rpm/rad] kP_phi when gains = explicit
    kd_roll: 0  # [rpm*s/rad] kD_phi when gains = explicit
    kp_pitch: 0  # [rpm/rad] kP_theta when gains = explicit
    kd_pitch: 0  # [rpm*s/rad] kD_theta when gains = explicit
    kp_yaw: 0  # [rpm/rad] kP_psi when gains = explicit
    kd_yaw: 0  # [rpm*s/rad] kD_psi when gains = explicit
manoeuvre:
  target:
    x: 1.15  # [m] leader target x, stepped at t = 0
    y: 1  # [m] leader target y
    z: 1.3  # [m] leader target z (up)
  shaping_omega: 0.9  # [rad/s] w_n of the second-order shaping filter
  shaping_zeta: 1  # zeta of the shaping filter
leader:
  kp:
    x: 1.5  # [1/s^2] leader position gain kP_x (eq. 2)
    y: 1.5  # [1/s^2] leader position gain kP_y
    z: 3  # [1/s^2] leader position gain kP_z
  kd:
    x: 2  # [1/s] leader velocity gain kD_x
    y: 2  # [1/s] leader velocity gain kD_y
    z: 3.5  # [1/s] leader velocity gain kD_z
follower:
  sensor: force_imu  # what the follower measures: force_imu (grip force, filtered IMU acceleration; physical: the six-axis grip sensor and the beam's direction at the grip)
  law: force  # force: the admittance law on the measured force; far_end: contact motion rebuilt from the beam's far end (physical only); position: a benchmark told the leader's position
  far_end_axes: yz  # the axes in which far_end rebuilds the contact motion from the beam
  virtual_mass:
    x: 0.3  # [kg] m_v, x axis
    y: 0.3  # [kg] m_v, y axis
    z: 0.3  # [kg] m_v, z axis
  damping:
    x: 3  # [N*s/m] c, x axis
    y: 3  # [N*s/m] c, y axis
    z: 3  # [N*s/m] c, z axis
  stiffness:
    x: 1  # [N/m] K, x axis
    y: 1  # [N/m] K, y axis
    z: 1  # [N/m] K, z axis
  accel_filter_rate: 20  # [1/s] N_a, bandwidth of the IMU acceleration filter
  derivative_filter_rate: 50  # [1/s] N, filter rate of the derivative of e
  p_x: 0.08  # [rad*kg/N] P_x = p_x / m
  p_y: 0.08  # [rad*kg/N] P_y = p_y / m
  d_x: 0.02  # [rad*s*kg/N] D_x = d_x / m
  d_y: 0.02  # [rad*s*kg/N] D_y = d_y / m
  p_z: 200  # [rpm/N] P_Z, the tuned vertical gain
  d_z: 2  # [rpm*s/N] D_Z
grip:
  kind: pin  # pin (no moment) or rigid (also a moment) grips
  stiffness: 20000  # [N/m] k_g, translational grip stiffness
  damping: 100  # [N*s/m] c_g, translational grip damping
  twist_damping: 0.01  # [N*m*s/rad] c_t, pin grip damping of the beam's spin about its axis
  rot_stiffness: 2000  # [N*m/rad] k_r, rigid grip rotational stiffness
  rot_damping: 20  # [N*m*s/rad] c_r, rigid grip rotational damping
simulation:
  horizon: 15  # [s] T, simulated time
  output_step: 0.004  # [s] output and metric sampling period; divides the horizon
  integrator: auto  # auto (rk4_dense for paper, CVODE BDF for physical), rk4_dense (RK4 with dense output), rk4 (step divides the output step) or SUNDIALS cvode
  rk4_step: 0.004  # [s] RK4 step; divides the output step
  dense_step: 0.03  # [s] rk4_dense step; divides the horizon
  cvode_rtol: 1e-08  # CVODE relative tolerance
  cvode_atol: 1e-10  # [state units] CVODE absolute tolerance, every state
  cvode_method: adams  # CVODE method: adams (fixed-point iteration) or bdf (Newton, for stiff systems)
  stiff_rtol: 1e-05  # relative tolerance of CVODE BDF when integrator = auto on the physical coupling
  stiff_atol: 1e-07  # [state units] absolute tolerance of CVODE BDF when integrator = auto on the physical coupling
  stiff_max_order: 4  # BDF order limit when integrator = auto on the physical coupling
  stiff_rk4_step: 0.001  # [s] RK4 step on the physical coupling (rk4_step is the paper coupling's); divides the output step
  cvode_jacobian: autodiff  # the BDF Newton iteration's Jacobian: autodiff (exact) or differences (CVODE's difference quotients)
  cvode_linear_solver: auto  # the BDF Newton iteration's linear solver: sparse (KLU, needs the autodiff Jacobian), dense (Eigen's LU), or auto (sparse with autodiff, dense with differences)
  cvode_max_order: 12  # CVODE maximum order (BDF uses at most 5)
  cvode_max_steps: 100000  # CVODE internal steps allowed between two output samples
  coupling: paper  # paper (the vehicles never touch) or physical (a rigid beam held by two grips)
  divergence_angle: 1.4  # [rad] |roll| or |pitch| at which a run diverges
  divergence_half_width: 500  # [m] a position beyond +-this on any axis diverges
  divergence_tilt: 1.4  # [rad] physical: the beam's tilt from horizontal that diverges
  divergence_stretch: 0.5  # [m] physical: a grip's stretch that diverges
tuning:
  metric: peak_abs  # figure of merit of a run: peak |Err_z|, RMS, IAE or |final Err_z|
