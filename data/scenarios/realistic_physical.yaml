# The realistic world on the physical coupling, flown as a crew flies it (docs/robust.md,
# "The realistic world on the physical coupling"): the beam on pins, the far_end law with integral
# action and a stiff admittance spring, and the pre-flight routine before the climb; the sensors,
# the wind and the model errors of realistic.yaml; 100 samples, judged at their 95th percentile.
#   tandemtune run --scenario data/scenarios/realistic_physical.yaml --masses 0.25:0.25:5 \
#     --pz 40:10:210 --out DIR
# The documented variant without the routine: add --set preflight.hover=0.
simulation:
  coupling: physical
grip:
  kind: pin
follower:
  law: far_end_integral
  # K_z = 50 N/m: the spring balance's standing error ΔT_F / (G K_z) is 50 times smaller than at
  # the default 1 N/m (docs/robust.md).
  stiffness:
    z: 50
  far_end_integral:
    gain: 20   # k_I [N/(m*s)]
    limit: 2000  # u_I,max [rpm]
preflight:
  hover: 10  # [s] tare on the ground, then 10 s of hover: accelerometer tare, mass from force, hover speed
  tare: on
  mass_from_force: on
  hover_thrust: on
vehicle:
  rotor_min: 3000  # [rpm] idle floor of a real ESC
  rotor_max: 10000
uncertainty:
  thrust_constant: 0.05  # ±5 % kF per vehicle: propeller and battery spread
disturbance:
  mass_estimate: 0.10  # the mass the crew is told, ±10 % (replaced by the routine's reading)
  force_sensor:
    noise: 0.1       # [N] σ of a small six-axis load cell at 50 Hz
    bandwidth: 50
    bias: 0.2        # [N] offset before a tare
    drift: 0.01      # [N/sqrt(s)] the offset's random walk after the tare: 0.05 N at the climb's end
  imu:
    accel_noise: 0.02  # [m/s^2]
    accel_bias: 0.05   # [m/s^2] before the hover's tare
  leader_position_noise: 0.02  # [m] RTK-grade GNSS
  wind:
    mean:
      x: 1.5
    turbulence: 0.5
    drag: 0.25
    beam_drag: 0.3
monte_carlo:
  samples: 100
  seed: 1
tuning:
  objective: quantile
  objective_level: 0.95
