levels: [[steering]]
tasks: {steering: {type: Steering, footprint_from: "1.8e308"}}
