# Spherical (RRP) manipulator: the notes' table (chapter 3, "EX.1 Spherical Robot (RRP)"):
#   link  a   alpha  d    theta
#   1     0   -90    d1   theta1
#   2     0    90    d2   theta2
#   3     0     0    d3   0        (d3 is the joint variable)
# with d1 = 0.5 m, d2 = 0.15 m; d3 travels 0.2 .. 1.0 m.
name: spherical
convention: standard
units: {length: m, angle: deg}
joints:
  - {name: theta1, type: revolute, a: 0, alpha: -90, d: 0.5, theta: 0, limits: [-170, 170], velocity: 120, effort: 100}
  - {name: theta2, type: revolute, a: 0, alpha: 90, d: 0.15, theta: 0, limits: [-120, 120], velocity: 120, effort: 100}
  - {name: d3, type: prismatic, a: 0, alpha: 0, d: 0, theta: 0, limits: [0.2, 1.0], velocity: 0.5, effort: 300}
