levels: [[extra_steering], [com]]
tasks: {com: {type: CoM}, extra_steering: {type: Steering, twist_from: com}}
