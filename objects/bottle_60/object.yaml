# written by graspsim objects import
name: bottle_60
description: plastic bottle, 60 mm diameter x 200 mm, kept light (0.3 kg)
shape:
  type: mesh
  file: bottle_60.obj
  collision: [collision/part_00.obj]
mass: 0.3
friction: {lateral: 0.8, spinning: 0.002, rolling: 0.0001}
grasp_types: [cylindrical, power]
color: [0.3, 0.6, 0.35, 1.0]
