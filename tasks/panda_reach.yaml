# Panda (Franka Emika's arm, from the example-robot-data package: pip install "wbqp[robots]"),
# fixed base, fingers locked: the hand's pose (held by default; set its target at run time),
# then the SRDF's default posture. Joint position and velocity limits hard.
# Run: wbqp stack panda_reach. Schema: docs/stack-files.md, docs/robots.md. Gains in 1/s, dt in s.
robot:
  urdf: package://example-robot-data/robots/panda_description/urdf/panda.urdf
  srdf: package://example-robot-data/robots/panda_description/srdf/panda.srdf
  home: default
  floating: false
  locked_joints: [panda_finger_joint1, panda_finger_joint2]
dt: 0.001
backend: default

levels:
  - [hand]
  - [posture]
constraints: [joint_limits, velocity_limits]

tasks:
  hand:
    type: Frame
    distal_link: panda_hand_tcp
    gain: 10.0
  posture:
    type: Posture
    gain: 1.0
  joint_limits:
    type: JointPositionLimits
    gain: 20.0
  velocity_limits:
    type: JointVelocityLimits
