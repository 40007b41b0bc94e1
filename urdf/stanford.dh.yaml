# Stanford arm (RRP + spherical wrist): Spong, Hutchinson & Vidyasagar, Example 3.3.4 (DH table),
# with the dimensions of Corke's Robotics Toolbox model (d1 = 0.412, d2 = 0.154, d6 = 0.263 m;
# prismatic stroke 0.3048 .. 1.27 m).
name: stanford
convention: standard
units: {length: m, angle: deg}
joints:
  - {name: theta1, type: revolute, a: 0, alpha: -90, d: 0.412, theta: 0, limits: [-170, 170], velocity: 120, effort: 100}
  - {name: theta2, type: revolute, a: 0, alpha: 90, d: 0.154, theta: 0, limits: [-170, 170], velocity: 120, effort: 100}
  - {name: d3, type: prismatic, a: 0, alpha: 0, d: 0, theta: 0, limits: [0.3048, 1.27], velocity: 0.5, effort: 300}
  - {name: theta4, type: revolute, a: 0, alpha: -90, d: 0, theta: 0, limits: [-170, 170], velocity: 180, effort: 20}
  - {name: theta5, type: revolute, a: 0, alpha: 90, d: 0, theta: 0, limits: [-90, 90], velocity: 180, effort: 20}
  - {name: theta6, type: revolute, a: 0, alpha: 0, d: 0.263, theta: 0, limits: [-170, 170], velocity: 180, effort: 20}
