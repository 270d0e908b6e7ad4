# Scenario (report §2.6.2, Figs. 7-8): the CoM along a 12 cm-radius circle at constant
# height, legs keeping their contacts, on the series-elastic MuJoCo model (the table's
# transmission figures), with the centralised controller.
# Run: wbqp run centauro_com_circle --out results/com_circle. Schema: docs/scenarios.md.
scenario: com_circle
stack: centauro_balance
radius: 0.12              # m
period: 10.0              # s per turn
duration: 10.0            # s
modes: [with_centralised]
sim: {gravity_method: force-distribution}
