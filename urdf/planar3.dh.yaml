# Three-link planar arm (course notes, chapter 3, "Ex. 1: Three-Link Planar Arm").
# All revolute axes parallel: a_i along the links, alpha_i = 0, d_i = 0.
name: planar3
convention: standard
units: {length: m, angle: deg}
gravity: [0, -9.81, 0]
joints:
  - {name: theta1, type: revolute, a: 1.0, limits: [-180, 180], velocity: 180, effort: 50}
  - {name: theta2, type: revolute, a: 0.8, limits: [-180, 180], velocity: 180, effort: 50}
  - {name: theta3, type: revolute, a: 0.5, limits: [-180, 180], velocity: 180, effort: 50}
