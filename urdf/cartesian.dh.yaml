# Cartesian (PPP) manipulator (course notes, chapter 1, "1. Cartesian manipulator (PPP)").
# DH table after Spong, Hutchinson & Vidyasagar, Robot Modeling and Control, Example 3.3 (PPP):
# three prismatic joints along mutually orthogonal axes.
name: cartesian
convention: standard
units: {length: m, angle: deg}
joints:
  - {name: d1, type: prismatic, theta: 0, d: 0.3, alpha: -90, a: 0, limits: [0, 0.8], velocity: 0.5, effort: 500}
  - {name: d2, type: prismatic, theta: -90, d: 0.3, alpha: -90, a: 0, limits: [0, 0.8], velocity: 0.5, effort: 500}
  - {name: d3, type: prismatic, theta: 0, d: 0.2, alpha: 0, a: 0, limits: [0, 0.6], velocity: 0.5, effort: 500}
