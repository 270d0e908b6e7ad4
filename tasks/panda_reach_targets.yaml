# The Panda's hand (tasks/panda_reach.yaml) to two targets in reach and one out of it (1 m
# ahead), 1.5 s each, the IK alone and in MuJoCo (rigid joints, position servos, gravity
# compensated). A target in reach is met to 1e-6 m; the one out of reach settles.
# Run: wbqp run panda_reach_targets --out results/panda_reach. Schema: docs/scenarios.md.
scenario: reach
stack: panda_reach
task: hand
targets:                  # m, world: offsets from the hand's home position
  - [0.10, 0.10, -0.10]
  - [-0.05, -0.15, 0.10]
  - [1.00, 0.00, 0.00]
hold: 1.5                 # s per target
modes: [kinematic, simulated]
