description: pen cap standing on its open end, 15 mm diameter x 50 mm
shape: {type: cylinder, radius: 0.0075, length: 0.05}
mass: 0.01
friction: {lateral: 0.8, spinning: 0.001, rolling: 0.0001}
grasp_types: [chuck]
color: [0.1, 0.2, 0.7, 1.0]
