# The hand comparison: bh3, sah and the human hand on every shipped object, with each
# object's own grasp types, 10 seeds each (12 object/type pairs x 3 hands x 10 = 360 trials).
#   graspsim experiment run experiments/hands.yaml -o results/ --jobs 2
#   graspsim experiment report results/ -o report/
name: hands
description: bh3 vs sah vs human on the shipped objects, suited grasp types, 10 seeds
hands: [bh3, sah, human]
objects: all
grasp_types: suited
seeds: 10
plan: library   # shipped plans (models/<hand>/plans/) where they exist, rule plans elsewhere
