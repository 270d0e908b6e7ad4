# CENTAURO wheeled motion (report §3): rolling contacts and zero camber first; then the
# pelvis pose, the wheel footprint in the pelvis frame (eq. 24-25) and the ICR steering
# (eq. 27-29); the posture last. The pelvis target (pose and twist, world) is set at run
# time; the steering reads the pelvis task's twist (twist_from).
# Schema: docs/stack-files.md; the equations: docs/wheeled.md. Gains in 1/s, dt in s.
robot: centauro
dt: 0.001
backend: default

levels:
  - [rolling, camber, contacts]
  - [pelvis, footprint, steering]
  - [posture]
constraints: [joint_limits, velocity_limits]

tasks:
  rolling:
    type: RollingContact   # the rim point at the ground does not slip (eq. 6-8); spin and steering free
    gain: 50.0             # 1/s, on the wheel heights only
  camber:
    type: Camber           # spin axes parallel to the ground (section 3.2)
    gain: 10.0
  contacts:
    type: Contact          # fixed contacts for standing; off while driving (scenarios switch them)
    gain: 50.0
    active: false
  pelvis:
    type: Pelvis           # eq. 22-23: the pose to track (x, y, z, rx, ry, rz)
    gain: 5.0
  footprint:
    type: WheelFootprint   # eq. 24-25: the wheel centres' x, y held in the pelvis frame
    base_link: pelvis
    gain: 2.0
    weight: 0.1
  steering:
    type: Steering         # eq. 27-29: ICR steering angles with the wheel-position regulation
    twist_from: pelvis
    footprint_from: footprint  # reshaping the footprint task's target steers the wheels there
    gain: 10.0             # 1/s
    rate_limit: 2.0        # rad/s
    regulation_gain: 1.0   # 1/s
  posture:
    type: Posture          # home posture of the legs, torso and arms (not the wheels or steering)
    gain: 1.0
    disabled_joints: [j_wheel_1, j_wheel_2, j_wheel_3, j_wheel_4, ankle_yaw_1, ankle_yaw_2, ankle_yaw_3, ankle_yaw_4]
  joint_limits:
    type: JointPositionLimits
    gain: 20.0
  velocity_limits:
    type: JointVelocityLimits
