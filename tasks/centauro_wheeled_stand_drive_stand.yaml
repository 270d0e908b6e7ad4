# Scenario: stand on fixed contacts, drive 0.6 m on rolling contacts, stand again. The
# stack switches its Contact / RollingContact terms at each segment start (the fixed
# contacts are re-anchored where the wheels stopped). Schema: docs/scenarios.md.
scenario: wheeled
stack: centauro_wheeled
segments:
  - {label: stand, twist: [0.0, 0.0, 0.0], duration: 1.0, contacts: fixed}
  - {label: drive, twist: [0.3, 0.0, 0.0], duration: 2.25}
  - {label: brake, twist: [0.0, 0.0, 0.0], duration: 1.0}
  - {label: stand, twist: [0.0, 0.0, 0.0], duration: 1.0, contacts: fixed}
ramp: 0.5
modes: [with_centralised, kinematic]
sim: {gravity_method: force-distribution, wheel_shape: sphere}
