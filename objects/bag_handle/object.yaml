# written by graspsim objects import
name: bag_handle
description: 'a bag handle: arch on a 140 x 50 mm plate, 43 mm inside height, for hooking'
shape:
  type: mesh
  file: bag_handle.obj
  collision: [collision/part_00.obj, collision/part_01.obj, collision/part_02.obj, collision/part_03.obj,
    collision/part_04.obj]
mass: 0.2
friction: {lateral: 0.8, spinning: 0.002, rolling: 0.0001}
grasp_types: [hook]
color: [0.9, 0.55, 0.1, 1.0]
