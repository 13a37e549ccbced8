# Synergy-actuated SAH designs (seed 000 §IV.C, issue 26): how many motors along the SAH's
# principal motion directions (models/sah/pmd) a hand needs, with the thumb's abduction range,
# judged by planned grasps on four shipped objects of four grasp types. Each actuator costs 2
# points (the stock SAH's 13 independently driven joints cost 26), so the Pareto front of
# success vs actuators is the figure to read. The SAH's trials are 2.5 times slower than the
# BH3's.
#   graspsim design run designs/sah_synergies.yaml -o design-sah/ --jobs 2
#   graspsim design report design-sah/ -o design-sah-report/
name: sah_synergies
description: SAH driven by 2-8 PMD synergy motors, thumb abduction range
base: sah
parameters:
  motors: {synergies: true, range: [2, 8]}
  thumb_abduction_max:    # deg: the upper limit of the thumb's abduction (15 on the SAH)
    path: fingers[thumb].joints[thumb.abduction].limits[1]
    range: [15, 35]
constraints:
  pose: open              # the SAH's zero pose (thumb roll 0) puts the thumb into the index
objective:
  objects: [can_66, box_70, pen_cap, card]
  grasp_types: suited
  seeds: 2
  search: {budget: 192}
  penalties: {motors: 0.02}
heldout:
  household: {count: 8, seed: 2027, kinds: [can, box, pen_cap, card]}
  seeds: 3
  finalists: 3
optimiser:
  sampler: tpe
  seed: 0
  designs: 16
  prune_after: 2
  startup: 5
