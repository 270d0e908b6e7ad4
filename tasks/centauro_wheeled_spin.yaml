# Scenario: turn on the spot - a quarter turn to the left at 0.3 rad/s (the ICR at the
# pelvis origin: every wheel tangent to its circle). Schema: docs/scenarios.md.
scenario: wheeled
stack: centauro_wheeled
segments:
  - {label: turn on the spot, twist: [0.0, 0.0, 0.3], duration: 5.486}   # pi/2 rad with the 0.5 s ramp
  - {label: stop, twist: [0.0, 0.0, 0.0], duration: 1.0}
ramp: 0.5
modes: [with_centralised, kinematic]
sim: {gravity_method: force-distribution, wheel_shape: sphere}
