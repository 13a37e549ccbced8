"""Hand-design optimisation: parametric hands from a base hand.yaml, judged by planned grasps.

``spec`` reads a design spec, ``paths`` addresses numbers in hand.yaml, ``build`` writes a
design as a hand folder, ``constraints`` checks it, ``objective`` scores a hand through the
experiment engine, ``evaluate`` judges one design, ``heldout`` finds or generates the held-out
objects, ``study`` holds the Optuna side, ``folder`` the output folder, ``run`` the study loop,
``report`` its report (docs/design-search.md).
"""
