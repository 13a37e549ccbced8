description: >-
  a key-like plate, 3 mm thick: an 18 mm blade under a 30 mm bow, standing upright in a
  low 35 x 25 mm foot so the bow can be pinched between thumb and index side
shape:
  type: compound
  parts:
    - {type: box, size: [0.035, 0.025, 0.01], xyz: [0, 0, 0.005]}
    - {type: box, size: [0.018, 0.003, 0.04], xyz: [0, 0, 0.03]}
    - {type: box, size: [0.03, 0.003, 0.025], xyz: [0, 0, 0.0625]}
mass: 0.03
friction: {lateral: 0.8, spinning: 0.002, rolling: 0.0001}
grasp_types: [lateral_pinch]
color: [0.8, 0.65, 0.2, 1.0]
