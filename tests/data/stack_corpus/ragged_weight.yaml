levels: [[arm2]]
tasks: {arm2: {type: Frame, distal_link: arm2_8, weight: [1.0, [2.0, 3.0]]}}
