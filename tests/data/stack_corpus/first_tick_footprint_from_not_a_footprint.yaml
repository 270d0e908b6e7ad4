levels: [[camber], [steering]]
tasks: {camber: {type: Camber}, steering: {type: Steering, footprint_from: camber}}
