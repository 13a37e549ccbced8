# Hand-design search on the BH3 (issue 26): finger link lengths, finger spread, the thumb's
# base pose and its lateral range, judged by planned precision grasps (chuck, lateral pinch:
# the BH3's weak grasp types) on 12 generated training objects (caps, small spheres, cards,
# keys in stands; a draw of their own, seed 2025) x 2 seeds; the finalists also on 24 generated
# held-out objects of the same kinds (seed 2026; the spec refuses a training draw sharing one
# of them), 3 seeds each: 72 trials a hand. A seed only jitters the object by 2 mm and 2 deg,
# so objects, not seeds, are what narrows the interval honestly.
#   graspsim design run designs/bh3_links.yaml -o design-bh3/ [--budget 24]
#   graspsim design report design-bh3/ -o design-bh3-report/
# Values are in hand.yaml's own units (the BH3 says units: deg); a scale parameter multiplies
# every path's base value, so one number stretches a link together with its collision
# capsule and fingertip point.
name: bh3_links
description: BH3 link lengths, spread and thumb base for precision grasps
base: bh3
parameters:
  finger_length:          # proximal + distal links of the index and middle fingers
    scale: true
    range: [0.7, 1.3]
    paths:
      - fingers[index].joints[index.distal].origin.xyz[2]
      - fingers[index].joints[index.proximal].link.collision[0].to[2]
      - fingers[index].joints[index.distal].link.collision[0].to[2]
      - fingers[index].tip.point[2]
      - fingers[middle].joints[middle.distal].origin.xyz[2]
      - fingers[middle].joints[middle.proximal].link.collision[0].to[2]
      - fingers[middle].joints[middle.distal].link.collision[0].to[2]
      - fingers[middle].tip.point[2]
  thumb_length:           # the thumb's proximal + distal links
    scale: true
    range: [0.7, 1.4]
    paths:
      - fingers[thumb].joints[thumb.distal].origin.xyz[2]
      - fingers[thumb].joints[thumb.proximal].link.collision[0].to[2]
      - fingers[thumb].joints[thumb.distal].link.collision[0].to[2]
      - fingers[thumb].tip.point[2]
  spread:                 # the index and middle bases' distance from the palm's midline
    scale: true
    range: [0.6, 1.5]
    paths:
      - fingers[index].joints[index.lateral].origin.xyz[1]
      - fingers[middle].joints[middle.lateral].origin.xyz[1]
  thumb_height:           # m: where the thumb leaves the palm, along the fingers
    path: fingers[thumb].joints[thumb.lateral].origin.xyz[2]
    range: [0.008, 0.05]
  thumb_pitch:            # deg: the thumb base's tilt out of the palm (-60 on the BH3)
    path: fingers[thumb].joints[thumb.lateral].origin.rpy[1]
    range: [-80, -35]
  thumb_lateral_max:      # deg: the upper limit of the thumb's lateral joint
    path: fingers[thumb].joints[thumb.lateral].limits[1]
    range: [20, 50]
constraints:
  # no self-collision at the zero pose (the BH3's own open pose turns the index and middle
  # lateral joints toward each other: their distal links overlap by 4 mm even on the stock hand)
  pose: zero
  max_span: 0.30          # m
  max_mass: 1.0           # kg
objective:
  # 12 generated objects of the held-out kinds, a draw of their own (seed 2025; the spec
  # refuses a draw that shares an object with the held-out one): 24 trials a design, where
  # pen_cap, card and sphere_25 (6 trials) let 6 of 24 designs score 100 % (docs/
  # design-search.md)
  household: {count: 12, seed: 2025, kinds: [pen_cap, small_sphere, card, key]}
  grasp_types: suited
  seeds: 2
  search: {budget: 192}
  penalties: {mass: 0.0}
heldout:
  household: {count: 24, seed: 2026, kinds: [pen_cap, small_sphere, card, key]}
  seeds: 3
  finalists: 2
optimiser:
  sampler: tpe
  seed: 0
  designs: 24
  prune_after: 4          # a design below the median after 4 of the 8 objects (one of each
                          # kind) stops there
  startup: 5
