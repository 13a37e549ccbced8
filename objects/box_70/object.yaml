description: cardboard box, 70 mm cube
shape: {type: box, size: [0.07, 0.07, 0.07]}
mass: 0.2
friction: {lateral: 0.8, spinning: 0.002, rolling: 0.0001}
grasp_types: [power]
color: [0.75, 0.6, 0.35, 1.0]
