"""The collision margin the physics engine adds around each shape type (m).

PyBullet collides with cylinders and convex hulls (meshes) inflated by a 1 mm margin, with
boxes whose edges are rounded by 1 mm, and with spheres and capsules as they are (measured by
tests/scene/test_distance.py).
Stage 1 of the planner (numpy geometry) inflates the same shapes so that it agrees with the
physics check.
"""

ENGINE_MARGIN: dict[str, float] = {"cylinder": 0.001, "mesh": 0.001}

#: m a shape type's edges are rounded by: PyBullet shrinks a box by its margin and inflates
#: it again, so its faces stay where they are and its edges and corners are rounded
ENGINE_ROUNDING: dict[str, float] = {"box": 0.001}
