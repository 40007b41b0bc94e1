# Unimation PUMA 560: the model the literature uses, standard DH (as in the course notes, chapter 3).
#
# Kinematics and dynamics as in Corke's Robotics Toolbox (mdl_puma560 / models.DH.Puma560):
#   link inertias, masses and centres of mass (frame i): B. Armstrong, O. Khatib, J. Burdick,
#     "The explicit dynamic model and inertial parameters of the PUMA 560 arm", IEEE ICRA 1986;
#   motor inertia Jm, gear ratio G, viscous B and Coulomb Tc friction (motor side):
#     P. Corke, B. Armstrong-Helouvry, "A search for consensus among model parameters reported for
#     the PUMA 560 robot", IEEE ICRA 1994.
#   Joint limits: Corke's qlim. Torque limits: the joint peak torques commonly quoted with this model.
#   Velocity limits: nominal values (not from the sources above), used for time-optimal retiming.
#
# d1 = 0.67183 m (26.45 in, as in the Robotics Toolbox for Python's Puma560) puts the base frame at
# the floor (shoulder height); Corke's MATLAB mdl_puma560 has d1 = 0.
# The notes' symbolic table (d1, a2, -d2, d4, d6 with a3 = 0) is a simplified form of this arm:
# tests/course/test_ch3_dh.py shows the shoulder offset may sit on joint 2 or joint 3 (z1 || z2).
#
# inertia_check: psd -- the published inertias are not all physically consistent: link 1 is the lumped
# inertia about the joint-1 axis only (Iyy = 0.35, others 0) and link 3's principal moments
# (0.066, 0.086, 0.0125) violate the triangle inequality. They are kept as published so that the
# toolbox's rne / inertia / accel values are reproduced.
name: puma560
convention: standard
units: {length: m, angle: deg}
gravity: [0, 0, -9.81]
inertia_check: psd
poses:
  qz: [0, 0, 0, 0, 0, 0]          # zero angles
  qr: [0, 90, -90, 0, 0, 0]       # ready: arm straight up
  qs: [0, 0, -90, 0, 0, 0]        # stretch: arm horizontal
  qn: [0, 45, -180, 0, 45, 0]     # nominal: a dexterous pose (Corke writes +180, outside qlim)
joints:
  - name: j1
    type: revolute
    a: 0
    alpha: 90
    d: 0.67183
    theta: 0
    limits: [-160, 160]
    velocity: 130
    effort: 97.6
    mass: 0
    com: [0, 0, 0]
    inertia: {ixx: 0, iyy: 0.35, izz: 0, ixy: 0, ixz: 0, iyz: 0}
    motor: {inertia: 200.0e-6, gear: -62.6111, viscous: 1.48e-3, coulomb: [0.395, -0.435]}
  - name: j2
    type: revolute
    a: 0.4318
    alpha: 0
    d: 0
    theta: 0
    limits: [-45, 225]
    velocity: 130
    effort: 186.4
    mass: 17.4
    com: [-0.3638, 0.006, 0.2275]
    inertia: {ixx: 0.13, iyy: 0.524, izz: 0.539, ixy: 0, ixz: 0, iyz: 0}
    motor: {inertia: 200.0e-6, gear: 107.815, viscous: 0.817e-3, coulomb: [0.126, -0.071]}
  - name: j3
    type: revolute
    a: 0.0203
    alpha: -90
    d: 0.15005
    theta: 0
    limits: [-225, 45]
    velocity: 130
    effort: 89.4
    mass: 4.8
    com: [-0.0203, -0.0141, 0.070]
    inertia: {ixx: 0.066, iyy: 0.086, izz: 0.0125, ixy: 0, ixz: 0, iyz: 0}
    motor: {inertia: 200.0e-6, gear: -53.7063, viscous: 1.38e-3, coulomb: [0.132, -0.105]}
  - name: j4
    type: revolute
    a: 0
    alpha: 90
    d: 0.4318
    theta: 0
    limits: [-110, 170]
    velocity: 230
    effort: 24.2
    mass: 0.82
    com: [0, 0.019, 0]
    inertia: {ixx: 1.8e-3, iyy: 1.3e-3, izz: 1.8e-3, ixy: 0, ixz: 0, iyz: 0}
    motor: {inertia: 33.0e-6, gear: 76.0364, viscous: 71.2e-6, coulomb: [11.2e-3, -16.9e-3]}
  - name: j5
    type: revolute
    a: 0
    alpha: -90
    d: 0
    theta: 0
    limits: [-100, 100]
    velocity: 230
    effort: 20.1
    mass: 0.34
    com: [0, 0, 0]
    inertia: {ixx: 0.3e-3, iyy: 0.4e-3, izz: 0.3e-3, ixy: 0, ixz: 0, iyz: 0}
    motor: {inertia: 33.0e-6, gear: 71.923, viscous: 82.6e-6, coulomb: [9.26e-3, -14.5e-3]}
  - name: j6
    type: revolute
    a: 0
    alpha: 0
    d: 0
    theta: 0
    limits: [-266, 266]
    velocity: 230
    effort: 21.3
    mass: 0.09
    com: [0, 0, 0.032]
    inertia: {ixx: 0.15e-3, iyy: 0.15e-3, izz: 0.04e-3, ixy: 0, ixz: 0, iyz: 0}
    motor: {inertia: 33.0e-6, gear: 76.686, viscous: 36.7e-6, coulomb: [3.96e-3, -10.5e-3]}
