# SCARA (RRP) manipulator (course notes, chapter 1, "5. SCARA ... manipulator (RRP)").
# DH table after Spong, Hutchinson & Vidyasagar, Example 3.3.5, without the wrist roll (the notes'
# RRP form): two parallel vertical revolute axes, then a vertical slide (alpha2 = 180 deg, so d3
# moves the tool down).
name: scara
convention: standard
units: {length: m, angle: deg}
joints:
  - {name: theta1, type: revolute, a: 0.4, alpha: 0, d: 0.4, theta: 0, limits: [-160, 160], velocity: 180, effort: 80}
  - {name: theta2, type: revolute, a: 0.3, alpha: 180, d: 0, theta: 0, limits: [-150, 150], velocity: 180, effort: 40}
  - {name: d3, type: prismatic, a: 0, alpha: 0, d: 0, theta: 0, limits: [0, 0.3], velocity: 0.5, effort: 200}
