description: >-
  a stiff 85 x 54 mm card, 4 mm thick, standing upright in a low foot (a card holder):
  a rigid hand cannot pick a 1 mm card lying flat on the table, so the card stands with
  its long edge in the foot and the thumb pinches it against the side of the index
shape:
  type: compound
  parts:
    - {type: box, size: [0.095, 0.03, 0.01], xyz: [0, 0, 0.005]}
    - {type: box, size: [0.085, 0.004, 0.054], xyz: [0, 0, 0.037]}
mass: 0.06
friction: {lateral: 0.8, spinning: 0.002, rolling: 0.0001}
grasp_types: [lateral_pinch]
color: [0.95, 0.95, 0.9, 1.0]
