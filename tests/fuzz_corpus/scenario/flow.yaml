attitude:
  gains: explicit
  explicit: {kp_roll: 40, kd_roll: 10, kp_pitch: 40, kd_pitch: 10, kp_yaw: 900, kd_yaw: 400}
