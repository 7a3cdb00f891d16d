payload:
  mass: 2.5
follower:
  p_z: 140
simulation:
  integrator: cvode
