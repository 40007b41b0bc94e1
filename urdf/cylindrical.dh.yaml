# Cylindrical (RPP) manipulator (course notes, chapter 1, "2. Cylindrical manipulator (RPP)").
# DH table after Spong, Hutchinson & Vidyasagar, Example 3.3.2: a base rotation theta1, a vertical
# slide d2 and a horizontal (radial) slide d3.
name: cylindrical
convention: standard
units: {length: m, angle: deg}
joints:
  - {name: theta1, type: revolute, a: 0, alpha: 0, d: 0.5, theta: 0, limits: [-170, 170], velocity: 120, effort: 100}
  - {name: d2, type: prismatic, a: 0, alpha: -90, d: 0.2, theta: 0, limits: [0, 0.8], velocity: 0.5, effort: 500}
  - {name: d3, type: prismatic, a: 0, alpha: 0, d: 0.3, theta: 0, limits: [0, 0.6], velocity: 0.5, effort: 500}
