description: wooden bead, 25 mm diameter
shape: {type: sphere, radius: 0.0125}
mass: 0.02
friction: {lateral: 0.8, spinning: 0.001, rolling: 0.0005}
grasp_types: [chuck]
color: [0.55, 0.35, 0.2, 1.0]
