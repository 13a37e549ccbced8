"""Hand-design optimisation: parametric hands from a base hand.yaml, judged by planned grasps.

``spec`` reads a design spec, ``paths`` addresses numbers in hand.yaml, ``build`` writes a
design as a hand folder, ``constraints`` checks it, ``objective`` scores it through the
experiment engine, ``study`` holds the Optuna side, ``run`` the study loop, ``report`` its
report (docs/design-search.md).
"""
