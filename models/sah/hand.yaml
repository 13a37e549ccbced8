# SAH hand spec (graspsim hand.yaml). Angles in degrees, lengths in metres.
name: sah
description: 'Schunk Anthropomorphic Hand (SAH), after seed 000 and facts.md section 2: four identical
  fingers (thumb, index, middle, ring), each base abduction, proximal (inner) and middle (outer) flexion
  plus a distal joint coupled 1:1 to the middle one; the thumb sits on a palm ''thumb roll'' joint (0..90
  deg). 13 independent joints in seed 000 Table II order. Palm frame: z along the fingers, y toward the
  thumb/index side, x out of the palm (fingers flex toward +x). Finger base positions and the thumb base
  offset/orientation are the Simox figures; the thumb-roll frame is turned 180 deg about y so that the
  thumb base lands on the index side below the finger bases (our reading of the Simox frames). Collision
  shapes are capsules; masses are estimates (about 2.3 kg in all).'
units: deg
palm:
  link: palm
  mass: 1.0
  color: [0.55, 0.57, 0.62, 1]
  collision:
  - type: box
    size: [0.03, 0.104, 0.14]
    origin:
      xyz: [-0.003, 0.0, 0.075]
palm_frame:
  xyz: [0.012, 0.0, 0.09]
  rpy: [0, 0, 0]
approach_axis: [1, 0, 0]
joints: []
fingers:
- name: thumb
  tip:
    link: thumb_distal
    point: [0, 0, 0.029]
  joints:
  - name: thumb.roll
    origin:
      xyz: [-0.003, 0.0271, 0.0]
      rpy: [0, 180, 0]
    axis: [0, 0, 1]
    limits: [0, 90]
    effort: 4.0
    velocity: 1.5
    link:
      name: thumb_palm
      mass: 0.35
      collision:
      - type: capsule
        radius: 0.014
        from: [0, 0.012, -0.045]
        to: [0, 0.058, -0.082]
  - name: thumb.abduction
    origin:
      xyz: [0, 0.0855, -0.10282]
      rpy: [-179.3, 35, 90]
    axis: [1, 0, 0]
    limits: [-15, 15]
    effort: 3.0
    velocity: 2.0
    link:
      name: thumb_base
      mass: 0.06
      collision: []
      visual:
      - {type: sphere, radius: 0.009}
  - name: thumb.inner
    axis: [0, 1, 0]
    limits: [-4, 75]
    effort: 3.0
    velocity: 2.0
    link:
      name: thumb_proximal
      mass: 0.18
      collision:
      - type: capsule
        radius: 0.0105
        from: [0, 0, 0.012]
        to: [0, 0, 0.0638]
  - name: thumb.outer
    origin:
      xyz: [0, 0, 0.0678]
    axis: [0, 1, 0]
    limits: [4, 75]
    effort: 1.5
    velocity: 2.0
    link:
      name: thumb_middle
      mass: 0.07
      collision:
      - type: capsule
        radius: 0.0095
        from: [0, 0, 0.004]
        to: [0, 0, 0.026]
  - name: thumb.distal
    origin:
      xyz: [0, 0, 0.03]
    axis: [0, 1, 0]
    limits: [4, 75]
    effort: 1.5
    velocity: 2.0
    follows: thumb.outer
    ratio: 1.0
    link:
      name: thumb_distal
      mass: 0.05
      collision:
      - type: capsule
        radius: 0.009
        from: [0, 0, 0.004]
        to: [0, 0, 0.02]
- name: index
  tip:
    link: index_distal
    point: [0, 0, 0.029]
  joints:
  - name: index.abduction
    origin:
      xyz: [-0.003, 0.04025, 0.15584]
    axis: [1, 0, 0]
    limits: [-15, 15]
    effort: 3.0
    velocity: 2.0
    link:
      name: index_base
      mass: 0.06
      collision: []
      visual:
      - {type: sphere, radius: 0.009}
  - name: index.inner
    axis: [0, 1, 0]
    limits: [-4, 75]
    effort: 3.0
    velocity: 2.0
    link:
      name: index_proximal
      mass: 0.18
      collision:
      - type: capsule
        radius: 0.0105
        from: [0, 0, 0.012]
        to: [0, 0, 0.0638]
  - name: index.outer
    origin:
      xyz: [0, 0, 0.0678]
    axis: [0, 1, 0]
    limits: [4, 75]
    effort: 1.5
    velocity: 2.0
    link:
      name: index_middle
      mass: 0.07
      collision:
      - type: capsule
        radius: 0.0095
        from: [0, 0, 0.004]
        to: [0, 0, 0.026]
  - name: index.distal
    origin:
      xyz: [0, 0, 0.03]
    axis: [0, 1, 0]
    limits: [4, 75]
    effort: 1.5
    velocity: 2.0
    follows: index.outer
    ratio: 1.0
    link:
      name: index_distal
      mass: 0.05
      collision:
      - type: capsule
        radius: 0.009
        from: [0, 0, 0.004]
        to: [0, 0, 0.02]
- name: middle
  tip:
    link: middle_distal
    point: [0, 0, 0.029]
  joints:
  - name: middle.abduction
    origin:
      xyz: [-0.003, 0.0, 0.16056]
    axis: [1, 0, 0]
    limits: [-15, 15]
    effort: 3.0
    velocity: 2.0
    link:
      name: middle_base
      mass: 0.06
      collision: []
      visual:
      - {type: sphere, radius: 0.009}
  - name: middle.inner
    axis: [0, 1, 0]
    limits: [-4, 75]
    effort: 3.0
    velocity: 2.0
    link:
      name: middle_proximal
      mass: 0.18
      collision:
      - type: capsule
        radius: 0.0105
        from: [0, 0, 0.012]
        to: [0, 0, 0.0638]
  - name: middle.outer
    origin:
      xyz: [0, 0, 0.0678]
    axis: [0, 1, 0]
    limits: [4, 75]
    effort: 1.5
    velocity: 2.0
    link:
      name: middle_middle
      mass: 0.07
      collision:
      - type: capsule
        radius: 0.0095
        from: [0, 0, 0.004]
        to: [0, 0, 0.026]
  - name: middle.distal
    origin:
      xyz: [0, 0, 0.03]
    axis: [0, 1, 0]
    limits: [4, 75]
    effort: 1.5
    velocity: 2.0
    follows: middle.outer
    ratio: 1.0
    link:
      name: middle_distal
      mass: 0.05
      collision:
      - type: capsule
        radius: 0.009
        from: [0, 0, 0.004]
        to: [0, 0, 0.02]
- name: ring
  tip:
    link: ring_distal
    point: [0, 0, 0.029]
  joints:
  - name: ring.abduction
    origin:
      xyz: [-0.003, -0.04025, 0.15584]
    axis: [1, 0, 0]
    limits: [-15, 15]
    effort: 3.0
    velocity: 2.0
    link:
      name: ring_base
      mass: 0.06
      collision: []
      visual:
      - {type: sphere, radius: 0.009}
  - name: ring.inner
    axis: [0, 1, 0]
    limits: [-4, 75]
    effort: 3.0
    velocity: 2.0
    link:
      name: ring_proximal
      mass: 0.18
      collision:
      - type: capsule
        radius: 0.0105
        from: [0, 0, 0.012]
        to: [0, 0, 0.0638]
  - name: ring.outer
    origin:
      xyz: [0, 0, 0.0678]
    axis: [0, 1, 0]
    limits: [4, 75]
    effort: 1.5
    velocity: 2.0
    link:
      name: ring_middle
      mass: 0.07
      collision:
      - type: capsule
        radius: 0.0095
        from: [0, 0, 0.004]
        to: [0, 0, 0.026]
  - name: ring.distal
    origin:
      xyz: [0, 0, 0.03]
    axis: [0, 1, 0]
    limits: [4, 75]
    effort: 1.5
    velocity: 2.0
    follows: ring.outer
    ratio: 1.0
    link:
      name: ring_distal
      mass: 0.05
      collision:
      - type: capsule
        radius: 0.009
        from: [0, 0, 0.004]
        to: [0, 0, 0.02]
poses:
  zero: {}
  open: {thumb.roll: 90, thumb.abduction: 0, thumb.inner: 0, thumb.outer: 4, index.abduction: 0, index.inner: 0,
    index.outer: 4, middle.abduction: 0.0, middle.inner: 0, middle.outer: 4, ring.abduction: 0, ring.inner: 0,
    ring.outer: 4}
  closed: {thumb.roll: 90, thumb.abduction: 0.0, thumb.inner: 50, thumb.outer: 45, index.abduction: 0.0,
    index.inner: 65, index.outer: 60, middle.abduction: 0.0, middle.inner: 65, middle.outer: 60, ring.abduction: 0.0,
    ring.inner: 65, ring.outer: 60}
grasps:
  hook:
    # a hook from below: palm up, straight fingers (drawn together) slide under the bar along
    # their length, then curl up around it; the thumb stays lateral, out of the way
    preshape: {thumb.roll: 0, thumb.abduction: 0.0, thumb.inner: 35, thumb.outer: 4, index.abduction: 8,
      index.inner: 0, index.outer: 4, middle.abduction: 0.0, middle.inner: 0, middle.outer: 4, ring.abduction: -8,
      ring.inner: 0, ring.outer: 4}
    closed: {thumb.roll: 0, thumb.abduction: 0.0, thumb.inner: 35, thumb.outer: 4, index.abduction: 8,
      index.inner: 0, index.outer: 30, middle.abduction: 0.0, middle.inner: 0, middle.outer: 30, ring.abduction: -8,
      ring.inner: 0, ring.outer: 30}
    approach: {orient: palm_up, move: fingers, offset: [0.011, 0.0, 0.15], standoff: 0.08}
  power:
    # as the cylindrical wrap, with the fingers and the thumb driven further in (palm contact)
    preshape: {thumb.roll: 15, thumb.abduction: 0.0, thumb.inner: 35, thumb.outer: 4, index.abduction: 0.0,
      index.inner: 0, index.outer: 4, middle.abduction: 0.0, middle.inner: 0, middle.outer: 4, ring.abduction: 0.0,
      ring.inner: 0, ring.outer: 4}
    closed: {thumb.roll: 90, thumb.abduction: 0.0, thumb.inner: 15, thumb.outer: 30, index.abduction: 0.0,
      index.inner: 65, index.outer: 70, middle.abduction: 0.0, middle.inner: 65, middle.outer: 70, ring.abduction: 0.0,
      ring.inner: 65, ring.outer: 70}
    # side approach for tall objects (a can), from the top for a box or a ball (side: auto); the
    # object's centre 40 mm out of the palm, 65 mm along it, the hand pitched 17 deg so the
    # thumb, rolling into opposition, reaches the near face; flipped (thumb below the fingers),
    # thumb pre-rolled only 15 deg: clears a tall bottle too (all four objects: seeds 0-9)
    approach: {offset: [0.04, 0.005, 0.065], tilt: 17.19, flip: true}
  cylindrical:
    # the hand comes in flipped (thumb below the fingers) with the thumb barely rolled (15 deg,
    # out of the approach path of a tall bottle) and rolls into opposition while the fingers
    # wrap; the object sits against the palm below the finger bases (bottle_60, can_66: 10/10)
    preshape: {thumb.roll: 15, thumb.abduction: 0.0, thumb.inner: 35, thumb.outer: 4, index.abduction: 0.0,
      index.inner: 0, index.outer: 4, middle.abduction: 0.0, middle.inner: 0, middle.outer: 4, ring.abduction: 0.0,
      ring.inner: 0, ring.outer: 4}
    closed: {thumb.roll: 90, thumb.abduction: 0.0, thumb.inner: 20, thumb.outer: 20, index.abduction: 0.0,
      index.inner: 50, index.outer: 60, middle.abduction: 0.0, middle.inner: 50, middle.outer: 60, ring.abduction: 0.0,
      ring.inner: 50, ring.outer: 60}
    approach: {offset: [0.036, -0.015, 0.055], flip: true}
  lateral_pinch:
    # key pinch of a standing plate: curled fingers, the index's radial side against one face;
    # the thumb, a straight post, rolls 30 -> 75 deg onto the other face
    preshape: {thumb.roll: 30, thumb.abduction: 0.0, thumb.inner: 35, thumb.outer: 4, index.abduction: 0.0,
      index.inner: 45, index.outer: 60, middle.abduction: 0.0, middle.inner: 45, middle.outer: 60, ring.abduction: 0.0,
      ring.inner: 45, ring.outer: 60}
    closed: {thumb.roll: 75, thumb.abduction: 0.0, thumb.inner: 35, thumb.outer: 4, index.abduction: 0.0,
      index.inner: 45, index.outer: 60, middle.abduction: 0.0, middle.inner: 45, middle.outer: 60, ring.abduction: 0.0,
      ring.inner: 45, ring.outer: 60}
    approach: {orient: spread_thin, offset: [0.04, 0.0535, 0.1]}
  chuck:
    preshape: {thumb.roll: 90, thumb.abduction: 0.0, thumb.inner: 15, thumb.outer: 15, index.abduction: 0.0,
      index.inner: 20, index.outer: 20, middle.abduction: 0.0, middle.inner: 20, middle.outer: 20, ring.inner: 70,
      ring.outer: 70}
    closed: {thumb.roll: 90, thumb.abduction: 0.0, thumb.inner: 35, thumb.outer: 30, index.abduction: 0.0,
      index.inner: 40, index.outer: 35, middle.abduction: 0.0, middle.inner: 40, middle.outer: 35, ring.inner: 70,
      ring.outer: 70}
mapping:
  # Direct joint mapping from the CyberGlove-22 (seed 000, 'approximate 1-1'): every SAH joint
  # follows its glove counterpart; middle abduction is fixed at 0 because the glove measures
  # abduction relative to the middle finger. Human abduction is positive when fingers spread;
  # SAH index abduction is positive toward the middle finger, hence the -1.
  source: cyberglove22
  units: deg
  fingers: {thumb: thumb, index: index, middle: middle, ring: ring}
  joints:
    thumb.roll: {from: thumb.rotation}
    thumb.abduction: {from: thumb_index.abduction, gain: 0.5, offset: -10}
    thumb.inner: {from: thumb.mcp}
    thumb.outer: {from: {thumb.ip: 0.6, thumb.mcp: 0.2}}
    index.abduction: {from: {middle_index.abduction: -1.0}}
    index.inner: {from: index.mcp}
    index.outer: {from: {index.pip: 0.55, index.dip: 0.45}}
    middle.abduction: {fixed: 0}
    middle.inner: {from: middle.mcp}
    middle.outer: {from: {middle.pip: 0.55, middle.dip: 0.45}}
    ring.abduction: {from: ring_middle.abduction}
    ring.inner: {from: ring.mcp}
    ring.outer: {from: {ring.pip: 0.55, ring.dip: 0.45}}
