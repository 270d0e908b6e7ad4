# Scenario: 1 m straight ahead at 0.25 m/s, then stop (docs/wheeled.md).
# Run: wbqp run centauro_wheeled_straight --out results/straight. Schema: docs/scenarios.md.
scenario: wheeled
stack: centauro_wheeled
segments:
  - {label: drive 1 m, twist: [0.25, 0.0, 0.0], duration: 4.25}   # 0.25 m/s, reached in 0.5 s
  - {label: stop, twist: [0.0, 0.0, 0.0], duration: 1.0}
ramp: 0.5
modes: [with_centralised, kinematic]
sim: {gravity_method: force-distribution, wheel_shape: sphere}
