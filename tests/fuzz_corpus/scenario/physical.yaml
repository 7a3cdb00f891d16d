payload:
  mass: 2.5
  radius: 0.03
follower:
  law: far_end
  far_end_axes: xyz
grip:
  kind: rigid
  stiffness: 15000
  rot_damping: 10
simulation:
  coupling: physical
  integrator: auto
  stiff_rtol: 1e-6
  cvode_jacobian: differences
  divergence_tilt: 1.2
