levels: [[pelvis, com], [arm1, arm2], [posture]]
constraints: [contacts, joint_limits, velocity_limits]
tasks:
  contacts:
  pelvis:
    type: [&l0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol, lol, lol, lol, lol, lol, lol, lol, lol, lol, lol], &l1 [*l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0], &l2 [*l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1]]
  com:
  arm1:
  arm2:
  posture:
  joint_limits:
    gain: 20.0
  velocity_limits:
