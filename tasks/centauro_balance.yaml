# CENTAURO kinematic balancing (report §2.5, §2.6.2): contacts first, then the CoM
# (x, y and height) with the pelvis orientation, then the posture.
# Schema: docs/stack-files.md. Gains in 1/s, dt in s.
robot: centauro
dt: 0.001
backend: default

levels:
  - [contacts]
  - [com, pelvis]
  - [posture]
constraints: [joint_limits, velocity_limits]

tasks:
  contacts:
    type: Contact          # every wheel's contact point held (eq. 4-7), wheels not spinning
    gain: 50.0             # 1/s: corrects the integration drift at saturated joint speeds
  com:
    type: CoM              # eq. 20-21; the target is set at run time (world, m)
    gain: 20.0
  pelvis:
    type: Pelvis           # eq. 22-23: orientation rows only (rx, ry, rz)
    indices: [3, 4, 5]
    gain: 20.0
  posture:
    type: Posture          # the home posture; resolves the ankle yaw at the singularity (eq. 26)
    gain: 2.0
  joint_limits:
    type: JointPositionLimits
    gain: 20.0
  velocity_limits:
    type: JointVelocityLimits
