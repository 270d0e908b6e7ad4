levels: [[steering]]
tasks: {steering: {type: Steering, normal: [1.0e+300, 0.0, 0.0]}}
