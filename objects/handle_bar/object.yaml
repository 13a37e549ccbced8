description: >-
  a 24 mm bar between two legs on feet; 44 mm of clearance under the bar and 102 mm
  between the legs, so fingers pass under it and lift it by hooking
shape:
  type: compound
  parts:   # design frame: table top z = 0; parts must not overlap (their volumes add up)
    - {type: box, size: [0.03, 0.07, 0.008], xyz: [-0.06, 0, 0.004]}
    - {type: box, size: [0.03, 0.07, 0.008], xyz: [0.06, 0, 0.004]}
    - {type: box, size: [0.018, 0.03, 0.06], xyz: [-0.06, 0, 0.038]}
    - {type: box, size: [0.018, 0.03, 0.06], xyz: [0.06, 0, 0.038]}
    - {type: cylinder, radius: 0.012, length: 0.102, xyz: [0, 0, 0.056], rpy: [0, 1.5707963267948966, 0]}
mass: 0.3
friction: {lateral: 0.8, spinning: 0.002, rolling: 0.0001}
grasp_types: [hook]
color: [0.35, 0.35, 0.38, 1.0]
