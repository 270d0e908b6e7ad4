levels: [[arm2]]
tasks: {arm2: {type: Frame, distal_link: arm2_8, gain: 10.0, hold_offset: [0.0, 0.0, 1.0e+308]}}
