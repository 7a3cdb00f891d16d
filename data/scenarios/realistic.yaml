# tandemtune scenario: the embedded default flown in a realistic world (docs/robust.md).
# The design (every key not set here) is the article's; a Monte Carlo sample's truth adds the
# figures below. Each figure is an assumption, stated with where it comes from.
vehicle:
  # Rotor limits on. A 1 kg quadrotor with kF = 1.4e-7 N/rpm^2 reaches 56 N at 10000 rpm: a
  # thrust-to-weight of 1.6 at the 5 kg payload, where hover needs 7830 rpm. 3000 rpm is an idle
  # floor of the kind ESCs keep so that the motors never stop.
  rotor_min: 3000
  rotor_max: 10000
uncertainty:
  # +-5 % thrust constant per vehicle: the spread between propellers of one batch and the thrust
  # lost with battery voltage over a flight.
  thrust_constant: 0.05
disturbance:
  # The payload mass the follower (and the schedule) is told is known to +-10 %: a scale's
  # reading of a beam with fixtures, cables and grips not weighed with it.
  mass_estimate: 0.10
  force_sensor:
    # A compact six-axis strain-gauge sensor of a 100-200 N range: datasheet noise of about
    # 0.05-0.1 N (one sigma) on the force axes at a 50-100 Hz output filter, and a zero offset
    # after taring that drifts by a few tenths of a newton with temperature over a flight.
    noise: 0.1
    bandwidth: 50
    bias: 0.2
  imu:
    # A MEMS accelerometer of the BMI088 / ICM-4268x class: noise density about 150 ug/sqrt(Hz),
    # that is 150e-6 * 9.81 * sqrt(125 Hz) = 0.016 m/s^2 at the 250 Hz hold, taken as 0.02; bias
    # after a level calibration within about 5 mg (0.05 m/s^2).
    accel_noise: 0.02
    accel_bias: 0.05
  # The leader's position from RTK GNSS or motion capture: 1-2 cm, taken as 2 cm white noise
  # (RTK's own output is slower and correlated; white at 250 Hz is the harder case).
  leader_position_noise: 0.02
  wind:
    # Light wind: 1.5 m/s mean along x, light turbulence of sigma 0.5 m/s (MIL-HDBK-1797 calls
    # sigma_w = 0.1 W20 light turbulence at W20 = 15 kn, 0.77 m/s; a sheltered test field has less).
    # The scale lengths are the handbook's low-altitude ones at 5 m (the defaults).
    mean:
      x: 1.5
    turbulence: 0.5
    # Linear drag: about 0.25 N s/m for a 1 kg quadrotor of 0.5 m span (measured rotor-drag
    # coefficients of this size lie between 0.1 and 0.4); the 2 m x 5 cm beam,
    # rho * Cd * A * |w| = 1.2 * 1.2 * 0.1 m^2 * 2 m/s = 0.3 N s/m, linearised at the wind's speed.
    drag: 0.25
    beam_drag: 0.3
monte_carlo:
  samples: 100
  seed: 1
tuning:
  # Tune for the 95th percentile of the samples' peak |Err_z|.
  objective: quantile
  objective_level: 0.95
