# The reference tick of the benchmarks (issue 8), the same problem for every library:
# CENTAURO at home, dt = 1 ms. Level 1 (hard): the four wheel contact points fixed (3-D
# each). Level 2: pelvis height and orientation, CoM x, y. Level 3: both arm end-effectors'
# 6-D poses held in the world. Level 4: the posture to home. Joint position and velocity
# limits hard. The pelvis height target (home + 5 cm sin(2 pi 0.5 t)) is set each tick by
# the benchmark. Weighted peers use the weights 100 / 10 / 0.01 for levels 2 / 3 / 4.
# Schema: docs/stack-files.md. Gains in 1/s, dt in s.
robot: centauro
dt: 0.001
backend: default

levels:
  - [pelvis, com]
  - [arm1, arm2]
  - [posture]
# Level 2 (the hands) may ask at most 1.5 rad/s (the 2-norm of its step; damped least
# squares beyond, a Levenberg–Marquardt trust region). In the conflict variant its targets
# are out of reach, and exact least squares then drives the directions the hands barely
# move (the ankle yaws, the knees) at their velocity limits, alternating tick to tick; the
# second-order error of those steps (|q̇|²dt²) reaches level 1's CoM (3.7e-5 m). Held
# hands ask less than 1.5 rad/s, so in the reference variant level 2 stays exact.
damping: {2: {step_limit: 1.5}}
constraints: [contacts, joint_limits, velocity_limits]

tasks:
  contacts:
    type: Contact                     # the contact points only (rows x, y, z of each wheel)
    indices: [0, 1, 2, 5, 6, 7, 10, 11, 12, 15, 16, 17]
    gain: 10.0
  pelvis:
    type: Pelvis                      # z, rx, ry, rz
    indices: [2, 3, 4, 5]
    gain: 10.0
  com:
    type: CoM                         # x, y
    indices: [0, 1]
    gain: 10.0
  arm1:
    type: Frame
    distal_link: arm1_8
    gain: 10.0
  arm2:
    type: Frame
    distal_link: arm2_8
    gain: 10.0
  posture:
    type: Posture
    gain: 1.0
  joint_limits:
    type: JointPositionLimits
    gain: 20.0
  velocity_limits:
    type: JointVelocityLimits
