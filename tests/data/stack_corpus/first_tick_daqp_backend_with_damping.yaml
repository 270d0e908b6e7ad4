backend: daqp
levels: [[arm2], ["a: b"]]
damping: {2: {step_limit: 1.5}}
tasks: {arm2: {type: Frame, distal_link: arm2_8}, "a: b": {type: Posture}}
