# Talos's CoM along a 3 cm circle in 4 s on both soles (tasks/talos_balance.yaml), the IK alone
# and in MuJoCo (rigid joints, position servos, gravity compensation on the soles' corners).
# Run: wbqp run talos_com_circle --out results/talos_com_circle. Schema: docs/scenarios.md.
scenario: com_circle
stack: talos_balance
radius: 0.03              # m
period: 4.0               # s per turn (at 2 s, the simulated Talos slides: docs/robots.md)
duration: 4.0             # s
modes: [kinematic, simulated]
