# Scenario: crab walk on wheels - 0.5 m sideways (left) at 0.2 m/s, the heading kept
# (the wheels steer a quarter turn first, at the steering rate limit). Schema: docs/scenarios.md.
scenario: wheeled
stack: centauro_wheeled
segments:
  - {label: crab left, twist: [0.0, 0.2, 0.0], duration: 2.75}
  - {label: stop, twist: [0.0, 0.0, 0.0], duration: 1.0}
ramp: 0.5
modes: [with_centralised, kinematic]
sim: {gravity_method: force-distribution, wheel_shape: sphere}
