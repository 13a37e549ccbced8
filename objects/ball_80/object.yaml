description: rubber ball, 80 mm diameter
shape: {type: sphere, radius: 0.04}
mass: 0.15
friction: {lateral: 0.9, spinning: 0.002, rolling: 0.0005}
grasp_types: [power]
color: [0.85, 0.2, 0.15, 1.0]
