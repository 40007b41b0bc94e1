# Articulated / elbow (RRR) manipulator (course notes, chapter 1, "4. Articulated manipulator (RRR)";
# chapter 3's two-joint example extended by an elbow): Spong, Hutchinson & Vidyasagar, Example 3.3.3.
name: elbow
convention: standard
units: {length: m, angle: deg}
joints:
  - {name: theta1, type: revolute, a: 0, alpha: 90, d: 0.5, theta: 0, limits: [-170, 170], velocity: 150, effort: 150}
  - {name: theta2, type: revolute, a: 0.5, alpha: 0, d: 0, theta: 0, limits: [-90, 90], velocity: 150, effort: 150}
  - {name: theta3, type: revolute, a: 0.5, alpha: 0, d: 0, theta: 0, limits: [-150, 150], velocity: 150, effort: 80}
