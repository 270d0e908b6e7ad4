robot: "cent\u0000auro.yaml"
