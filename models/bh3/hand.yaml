# BH3 hand spec (graspsim hand.yaml). Angles in degrees, lengths in metres.
# ASSUMED dimensions: see 'assumptions'.
name: bh3
description: 'BH3 three-fingered hand (Beijing University of Aeronautics and Astronautics, 3rd generation;
  seed 002): three identical fingers (thumb, index, middle), each a base lateral joint and two flexion
  joints, all independently driven (9 DOF). The thumb opposes the other two: it leaves the lower palm
  face pointing 60 deg out of the palm and curls toward the fingertips. Not the Barrett hand.'
assumptions: 'No public kinematic model of the BH3 exists. All dimensions, limits, masses and efforts
  in this file are ASSUMPTIONS chosen to be human-like: palm 80 x 90 x 25 mm, finger links 15 / 45 / 35
  mm (about an index finger of a 190 mm hand), fingers 42 mm apart, lateral +-20 deg, flexion 0..90 deg.'
units: deg
palm:
  link: palm
  mass: 0.35
  color: [0.35, 0.45, 0.6, 1]
  collision:
  - type: box
    size: [0.025, 0.08, 0.085]
    origin:
      xyz: [0.0, 0.0, 0.0425]
palm_frame:
  xyz: [0.0125, 0.0, 0.05]
  rpy: [0, 0, 0]
approach_axis: [1, 0, 0]
fingers:
- name: thumb
  tip:
    link: thumb_distal
    point: [0, 0, 0.035]
  joints:
  - name: thumb.lateral
    origin:
      xyz: [0.018, 0.0, 0.018]
      rpy: [0.0, -60.0, 180.0]
    axis: [1, 0, 0]
    limits: [-20, 20]
    effort: 1.5
    velocity: 2.5
    link:
      name: thumb_base
      mass: 0.03
      collision:
      - type: capsule
        radius: 0.009
        from: [0, 0, 0.0]
        to: [0, 0, 0.012]
  - name: thumb.proximal
    origin:
      xyz: [0, 0, 0.015]
    axis: [0, 1, 0]
    limits: [0, 90]
    effort: 1.5
    velocity: 2.5
    link:
      name: thumb_middle
      mass: 0.05
      collision:
      - type: capsule
        radius: 0.009
        from: [0, 0, 0.006]
        to: [0, 0, 0.041]
  - name: thumb.distal
    origin:
      xyz: [0, 0, 0.045]
    axis: [0, 1, 0]
    limits: [0, 90]
    effort: 1.0
    velocity: 2.5
    link:
      name: thumb_distal
      mass: 0.03
      collision:
      - type: capsule
        radius: 0.008
        from: [0, 0, 0.006]
        to: [0, 0, 0.027]
- name: index
  tip:
    link: index_distal
    point: [0, 0, 0.035]
  joints:
  - name: index.lateral
    origin:
      xyz: [0.0, 0.021, 0.095]
    axis: [1, 0, 0]
    limits: [-20, 20]
    effort: 1.5
    velocity: 2.5
    link:
      name: index_base
      mass: 0.03
      collision:
      - type: capsule
        radius: 0.009
        from: [0, 0, 0.0]
        to: [0, 0, 0.012]
  - name: index.proximal
    origin:
      xyz: [0, 0, 0.015]
    axis: [0, 1, 0]
    limits: [0, 90]
    effort: 1.5
    velocity: 2.5
    link:
      name: index_middle
      mass: 0.05
      collision:
      - type: capsule
        radius: 0.009
        from: [0, 0, 0.006]
        to: [0, 0, 0.041]
  - name: index.distal
    origin:
      xyz: [0, 0, 0.045]
    axis: [0, 1, 0]
    limits: [0, 90]
    effort: 1.0
    velocity: 2.5
    link:
      name: index_distal
      mass: 0.03
      collision:
      - type: capsule
        radius: 0.008
        from: [0, 0, 0.006]
        to: [0, 0, 0.027]
- name: middle
  tip:
    link: middle_distal
    point: [0, 0, 0.035]
  joints:
  - name: middle.lateral
    origin:
      xyz: [0.0, -0.021, 0.095]
    axis: [1, 0, 0]
    limits: [-20, 20]
    effort: 1.5
    velocity: 2.5
    link:
      name: middle_base
      mass: 0.03
      collision:
      - type: capsule
        radius: 0.009
        from: [0, 0, 0.0]
        to: [0, 0, 0.012]
  - name: middle.proximal
    origin:
      xyz: [0, 0, 0.015]
    axis: [0, 1, 0]
    limits: [0, 90]
    effort: 1.5
    velocity: 2.5
    link:
      name: middle_middle
      mass: 0.05
      collision:
      - type: capsule
        radius: 0.009
        from: [0, 0, 0.006]
        to: [0, 0, 0.041]
  - name: middle.distal
    origin:
      xyz: [0, 0, 0.045]
    axis: [0, 1, 0]
    limits: [0, 90]
    effort: 1.0
    velocity: 2.5
    link:
      name: middle_distal
      mass: 0.03
      collision:
      - type: capsule
        radius: 0.008
        from: [0, 0, 0.006]
        to: [0, 0, 0.027]
poses:
  zero: {}
  open: {thumb.lateral: 0, thumb.proximal: 0, thumb.distal: 0, index.lateral: 10, index.proximal: 0, index.distal: 0,
    middle.lateral: -10, middle.proximal: 0, middle.distal: 0}
  closed: {thumb.lateral: 0.0, thumb.proximal: 60, thumb.distal: 60, index.lateral: 0.0, index.proximal: 70,
    index.distal: 60, middle.lateral: 0.0, middle.proximal: 70, middle.distal: 60}
grasps:
  hook:
    # a hook from below: palm up, straight fingers slide under the bar (along the finger
    # direction), then curl up around it; 20/70 deg encloses the bar without pushing it over
    preshape: {thumb.lateral: 0.0, thumb.proximal: 0, thumb.distal: 0, index.lateral: 0.0, index.proximal: 0,
      index.distal: 0, middle.lateral: 0.0, middle.proximal: 0, middle.distal: 0}
    closed: {thumb.lateral: 0.0, thumb.proximal: 0, thumb.distal: 0, index.lateral: 0.0, index.proximal: 20,
      index.distal: 70, middle.lateral: 0.0, middle.proximal: 20, middle.distal: 70}
    approach: {orient: palm_up, move: fingers, offset: [0.014, 0.0, 0.085], standoff: 0.08}
  power:
    preshape: {thumb.lateral: 0, thumb.proximal: 0, thumb.distal: 0, index.lateral: 8, index.proximal: 10,
      index.distal: 5, middle.lateral: -8, middle.proximal: 10, middle.distal: 5}
    closed: {thumb.lateral: 0, thumb.proximal: 55, thumb.distal: 40, index.lateral: 8, index.proximal: 70,
      index.distal: 50, middle.lateral: -8, middle.proximal: 70, middle.distal: 50}
    # the object's centre 40 mm out of the palm and 55 mm along the fingers, the hand pitched
    # 17 deg (0.3 rad) about the spread line so the thumb reaches the near face: a box is pinned between
    # thumb and fingers below its top edges, a ball cupped below its equator, a can or bottle
    # wrapped from the side (box_70, ball_80, bottle_60, can_66: seeds 0-9 all hold)
    approach: {offset: [0.04, 0.0, 0.055], tilt: -17.19}
  cylindrical:
    preshape: {thumb.lateral: 0.0, thumb.proximal: 5, thumb.distal: 5, index.lateral: 0.0, index.proximal: 10,
      index.distal: 10, middle.lateral: 0.0, middle.proximal: 10, middle.distal: 10}
    closed: {thumb.lateral: 0.0, thumb.proximal: 50, thumb.distal: 50, index.lateral: 0.0, index.proximal: 60,
      index.distal: 60, middle.lateral: 0.0, middle.proximal: 60, middle.distal: 60}
  lateral_pinch:
    preshape: {thumb.lateral: 20, thumb.proximal: 10, thumb.distal: 0, index.lateral: 0, index.proximal: 60,
      index.distal: 60, middle.lateral: 0, middle.proximal: 70, middle.distal: 70}
    closed: {thumb.lateral: 20, thumb.proximal: 40, thumb.distal: 20, index.lateral: 0, index.proximal: 65,
      index.distal: 60, middle.lateral: 0, middle.proximal: 75, middle.distal: 75}
  chuck:
    preshape: {thumb.lateral: 0.0, thumb.proximal: 20, thumb.distal: 15, index.lateral: 0.0, index.proximal: 25,
      index.distal: 20, middle.lateral: 0.0, middle.proximal: 25, middle.distal: 20}
    closed: {thumb.lateral: 0.0, thumb.proximal: 40, thumb.distal: 30, index.lateral: 0.0, index.proximal: 45,
      index.distal: 35, middle.lateral: 0.0, middle.proximal: 45, middle.distal: 35}
mapping:
  # Direct joint mapping from the nine glove sensors seed 002 names: thumb rotation, thumb TMJ,
  # thumb IJ, thumb abduction, index and middle flexion (the 18-sensor glove's two bend
  # sensors per finger, MCP and PIP, read as seed 002's 'PIJ' and 'DIJ'), middle-index
  # abduction. The index and middle fingers share the measured spread, half each.
  source: cyberglove22
  units: deg
  fingers: {thumb: thumb, index: index, middle: middle}
  joints:
    thumb.lateral: {from: {thumb.rotation: 0.3, thumb_index.abduction: -0.3}}
    thumb.proximal: {from: thumb.mcp}
    thumb.distal: {from: thumb.ip}
    index.lateral: {from: {middle_index.abduction: -0.5}}
    index.proximal: {from: index.mcp}
    index.distal: {from: index.pip}
    middle.lateral: {from: {middle_index.abduction: 0.5}}
    middle.proximal: {from: middle.mcp}
    middle.distal: {from: middle.pip}
