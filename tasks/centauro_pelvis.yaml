# CENTAURO pelvis regulation (report §2.6.1): contacts first, then the pelvis height and
# orientation, then the CoM (x, y) with the posture. Static balance is a hard constraint:
# the CoM's ground projection stays 10 cm inside the support polygon (report §2.5).
# Below about 0.48 m the hip-pitch limits stop a purely vertical descent with the wheels
# fixed at the home footprint; the pelvis then shifts sideways (x, y are free at level 2).
# Schema: docs/stack-files.md. Gains in 1/s, dt in s.
robot: centauro
dt: 0.001
backend: default

levels:
  - [contacts]
  - [pelvis]
  - [com, posture]
# The pelvis level is damped (docs/hqp.md, "Damped levels"). Near 0.47 m a leg pressed on its
# hip-pitch limit is close to singular under its fixed wheel: the exact level would gain 1e-7
# on the pelvis by driving that leg at 10 rad/s, tick after tick, and the descent stalls there.
# λ = 1e-3 prices that motion and gives up about 1e-4 of the pelvis's own (its singular values
# in the contacts' nullspace are 0.09 to 0.12). benchmarks/pelvis_damping.py compares λ values.
damping: {2: 1.0e-3}
constraints: [joint_limits, velocity_limits, support_polygon]

tasks:
  contacts:
    type: Contact          # every wheel's contact point held (eq. 4-7), wheels not spinning
    gain: 50.0             # 1/s: corrects the integration drift at saturated joint speeds
  pelvis:
    type: Pelvis           # rows z, rx, ry, rz (eq. 22-23); x, y are left to the CoM task
    indices: [2, 3, 4, 5]
    gain: 10.0
  com:
    type: CoM              # x, y only (eq. 20-21)
    indices: [0, 1]
    gain: 10.0
    weight: 10.0
  posture:
    type: Posture
    gain: 2.0
  joint_limits:
    type: JointPositionLimits
    gain: 20.0
  velocity_limits:
    type: JointVelocityLimits
  support_polygon:
    type: CoMSupportPolygon
    margin: 0.10
    gain: 20.0
