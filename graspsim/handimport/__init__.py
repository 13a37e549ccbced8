"""`graspsim hands import`: a hand.yaml inferred from a URDF alone.

One role per module: ``structure`` checks the URDF's kinematic tree, ``meshes`` resolves and
copies (or replaces) its meshes, ``tree`` finds fingers and tips, ``roles`` joint roles, the
thumb, the approach axis and the palm frame, ``postures`` first-guess grasp postures,
``refine`` improves them with the planner, ``glove`` fits a glove mapping by fingertip
agreement, ``writer`` writes the commented hand.yaml and ``run`` ties them together.
"""
