# CENTAURO reaching with both hands while balancing (report §2.5, §2.6): the wheels' contacts
# first, then the CoM with the pelvis orientation, then the hands' positions, then the posture.
# A hand target out of reach is met as closely as the levels above allow: the contacts and the
# CoM do not give way, the hand does. The hand targets are held where the hands start; set them
# at run time (set_target, or drag them in `wbqp view centauro_reach`: docs/viewer.md).
# Schema: docs/stack-files.md. Gains in 1/s, dt in s.
robot: centauro
dt: 0.001
backend: default

levels:
  - [contacts]
  - [com, pelvis]
  - [left_hand, right_hand]
  - [posture]
constraints: [joint_limits, velocity_limits]

tasks:
  contacts:
    type: Contact          # every wheel's contact point held (eq. 4-7), wheels not spinning
    gain: 50.0
  com:
    type: CoM              # eq. 20-21: held where it starts (world, m)
    gain: 20.0
  pelvis:
    type: Pelvis           # eq. 22-23: orientation rows only (rx, ry, rz)
    indices: [3, 4, 5]
    gain: 20.0
  left_hand:
    type: Frame            # eq. 17-18: the left hand's position (world, m)
    distal_link: ball1_tip
    orientation: false
    gain: 10.0
  right_hand:
    type: Frame
    distal_link: ball2_tip
    orientation: false
    gain: 10.0
  posture:
    type: Posture          # the home posture (eq. 26)
    gain: 2.0
  joint_limits:
    type: JointPositionLimits
    gain: 20.0
  velocity_limits:
    type: JointVelocityLimits
