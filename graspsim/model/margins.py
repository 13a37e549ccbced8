"""The collision margin the physics engine adds around each shape type (m).

PyBullet collides with cylinders and convex hulls (meshes) inflated by a 1 mm margin, and
with spheres, capsules and boxes as they are (measured by tests/scene/test_distance.py).
Stage 1 of the planner (numpy geometry) inflates the same shapes so that it agrees with the
physics check.
"""

ENGINE_MARGIN: dict[str, float] = {"cylinder": 0.001, "mesh": 0.001}
