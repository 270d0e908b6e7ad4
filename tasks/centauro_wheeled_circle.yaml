# Scenario (report section 3.3, Figs. 9-11): the pelvis along a 2 m-radius circle, its
# angular velocity raised from 0.05 to 0.55 rad/s in 0.1 rad/s steps, each held for a
# quarter turn (59 s in all), on the series-elastic MuJoCo model and in kinematic mode.
# Run: wbqp run centauro_wheeled_circle --out results/wheeled_circle. Schema: docs/scenarios.md.
# The wheels are spheres of the wheel radius in MuJoCo (a rounded tyre, FACTS.md 3.7): with
# the description's flat cylinder the steering scrub torque makes the ankle yaws stick and
# slip near their 35 N m limit at 0.55 rad/s, and the stance rocks (docs/wheeled.md).
scenario: wheeled
stack: centauro_wheeled
circle:
  radius: 2.0                                  # m
  omega: [0.05, 0.15, 0.25, 0.35, 0.45, 0.55]  # rad/s
  turn: 0.25                                   # turns per step
ramp: 0.5                                      # s per velocity change
modes: [with_centralised, kinematic]
sim: {gravity_method: force-distribution, wheel_shape: sphere}
