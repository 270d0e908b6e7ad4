dt: 1.0e-320
levels: [[posture]]
tasks: {posture: {type: Posture}}
