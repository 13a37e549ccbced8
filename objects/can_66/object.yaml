description: drink can, 66 mm diameter x 120 mm, part full
shape: {type: cylinder, radius: 0.033, length: 0.12}
mass: 0.25
friction: {lateral: 0.8, spinning: 0.002, rolling: 0.0001}
grasp_types: [cylindrical, power]
color: [0.7, 0.72, 0.78, 1.0]
