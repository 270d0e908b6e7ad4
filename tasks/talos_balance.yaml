# Talos (PAL Robotics' humanoid, from the example-robot-data package: pip install "wbqp[robots]")
# balancing on both soles: the soles held flat where they stand (hard, 6 rows each), the CoM
# inside their support polygon (hard), then the CoM, then the torso and the grippers held, then
# the SRDF's half-sitting posture. Joint position and velocity limits hard.
# The sole rectangles are the foot collision boxes of talos_reduced_box.urdf (0.21 m x 0.13 m,
# their bottom face 3 mm below the sole frame). The grippers and the head are locked at home.
# Run: wbqp stack talos_balance. Schema: docs/stack-files.md, docs/robots.md. Gains in 1/s, dt in s.
robot:
  urdf: package://example-robot-data/robots/talos_data/robots/talos_reduced_box.urdf
  srdf: package://example-robot-data/robots/talos_data/srdf/talos.srdf
  home: half_sitting
  locked_joints: [gripper_left_joint, gripper_right_joint, head_1_joint, head_2_joint]
  contacts:
    left_foot: {frame: left_sole_link, length: 0.21, width: 0.13, center: [0.0, 0.0, -0.003]}
    right_foot: {frame: right_sole_link, length: 0.21, width: 0.13, center: [0.0, 0.0, -0.003]}
dt: 0.001
backend: default

levels:
  - [com]
  - [torso, left_hand, right_hand]
  - [posture]
# Level 2 (torso and grippers) may ask at most 1.5 rad/s (the 2-norm of its step; damped beyond).
# A gripper target out of reach otherwise swings the arm at up to 4.8 rad/s, and the
# second-order error of those steps reaches the CoM on level 1 (1.8e-5 m; 1.0e-6 m with the limit).
damping: {2: {step_limit: 1.5}}
constraints: [left_foot, right_foot, support_polygon, joint_limits, velocity_limits]

tasks:
  left_foot:
    type: SurfaceContact       # the sole held flat (x, y, z, rx, ry, rz)
    contact: left_foot
    gain: 100.0                # 1/s: corrects the integration drift
  right_foot:
    type: SurfaceContact
    contact: right_foot
    gain: 100.0
  support_polygon:
    type: CoMSupportPolygon    # follows the active contacts (a lifted foot leaves the polygon)
    margin: 0.02               # m
  com:
    type: CoM                  # the target is set at run time (world, m); held by default
    gain: 20.0
  torso:
    type: Frame
    distal_link: torso_2_link
    position: false            # its orientation only
    gain: 5.0
  left_hand:
    type: Frame
    distal_link: gripper_left_base_link
    gain: 5.0
  right_hand:
    type: Frame
    distal_link: gripper_right_base_link
    gain: 5.0
  posture:
    type: Posture              # the home posture (the SRDF's half_sitting)
    gain: 2.0
  joint_limits:
    type: JointPositionLimits
    gain: 20.0
  velocity_limits:
    type: JointVelocityLimits
