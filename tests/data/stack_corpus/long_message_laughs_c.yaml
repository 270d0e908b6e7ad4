levels: [[rolling, camber, contacts], [pelvis, footprint, steering], [posture]]
constraints: [joint_limits, velocity_limits]
tasks:
  rolling:
    type: RollingContact
  camber:
    type: Camber
  contacts:
    type: Contact
  pelvis:
    type: Pelvis
  footprint:
    type: WheelFootprint
    base_link: [&l0 [lol, lol, lol, lol, lol, lol, lol, lol, lol], &l1 [*l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0], &l2 [*l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1], &l3 [*l2, *l2, *l2, *l2, *l2, *l2, *l2, *l2, *l2]]
  steering:
    regulation_gain: 1.0
  posture:
  joint_limits:
    type: JointPositionLimits
    gain: 20.0
  velocity_limits:
