# Synergy-actuated hand designs (seed 000 §IV.C): the SAH with its 13 motors vs the same hand
# driven by 3 and by 2 motors along its first PMDs (models/sah_pmd3, models/sah_pmd2, built by
# `graspsim hands build sah --synergies 3|2`), on every shipped object with each object's own
# grasp types, 5 seeds each (12 object/type pairs x 3 hands x 5 = 180 trials).
#   graspsim experiment run experiments/sah_synergies.yaml -o results/ --jobs 2
#   graspsim experiment report results/ -o report/
# plan: rule gives every hand the rule plan (the synergy hands have no shipped plans, so the
# SAH's are left out to keep the comparison fair); plan: search plans every hand's cases.
name: sah_synergies
description: SAH with 13 motors vs 3 vs 2 synergy motors along its PMDs, suited grasp types, 5 seeds
hands: [sah, sah_pmd3, sah_pmd2]
objects: all
grasp_types: suited
seeds: 5
plan: rule
