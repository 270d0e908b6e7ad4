dt: 9007199254740992
levels: [[posture]]
tasks: {posture: {type: Posture}}
