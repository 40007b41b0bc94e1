# Two-link planar arm (course notes, chapter 3: the two-link example; chapters 4-6 use it too).
# DH table of the notes: link i has a_i, alpha_i = 0, d_i = 0, theta_i variable. l1 = l2 = 1 m.
# Link masses: point masses of 1 kg at the far end of each link (the notes' chapter 6 model).
name: planar2
convention: standard
units: {length: m, angle: deg}
gravity: [0, -9.81, 0]          # the arm moves in the vertical x-y plane (y up), as in the notes
poses:
  zero: [0, 0]
  elbow_up: [45, 90]
joints:
  - {name: theta1, type: revolute, a: 1.0, alpha: 0, d: 0, theta: 0, limits: [-180, 180], velocity: 180, effort: 50, mass: 1.0, com: [0, 0, 0]}
  - {name: theta2, type: revolute, a: 1.0, alpha: 0, d: 0, theta: 0, limits: [-180, 180], velocity: 180, effort: 50, mass: 1.0, com: [0, 0, 0]}
