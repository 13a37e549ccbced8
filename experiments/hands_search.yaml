# The hand comparison of experiments/hands.yaml with every case planned in the run
# (plan: search) instead of taken from the shipped plans: what a user gets on objects nobody
# planned in advance. Each (hand, object, type) is searched once, into results/plans/.
#   graspsim experiment run experiments/hands_search.yaml -o results/ --jobs 2
#   graspsim experiment report results/ -o report/
name: hands_search
description: bh3 vs sah vs human on the shipped objects, every case planned in the run
hands: [bh3, sah, human]
objects: all
grasp_types: suited
seeds: 10
plan: search   # each case searched once (default SearchConfig), reused by every seed
