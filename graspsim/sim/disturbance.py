"""The six-direction disturbance test run from a held grasp (facts.md section 5).

Gravity is switched off and a force m*a pushes the object's centre of mass along +x, -x,
+y, -y, +z, -z in turn; the held state is restored before each direction. The object's
motion is measured relative to the palm.
"""

from __future__ import annotations

import numpy as np

from graspsim.sim.engine import Engine as World
from graspsim.sim.engine import Snapshot
from graspsim.sim.results import DIRECTIONS, DirectionResult
from graspsim.sim.symmetry import NO_SYMMETRY, Symmetry, counted_rotation
from graspsim.sim.verdict import within_limits

_AXES = {"+x": (1, 0, 0), "-x": (-1, 0, 0), "+y": (0, 1, 0), "-y": (0, -1, 0),
         "+z": (0, 0, 1), "-z": (0, 0, -1)}


def relative_pose(world: World) -> np.ndarray:
    """Palm-from-object 4x4 transform."""
    return np.linalg.inv(world.palm_matrix()) @ world.object_matrix()


def motion_between(before: np.ndarray, after: np.ndarray,
                   symmetry: Symmetry = NO_SYMMETRY) -> tuple[float, float]:
    """Displacement (m) and rotation (degrees) between two palm-from-object transforms.

    The rotation leaves out any turn about the object's axis of symmetry (sim/symmetry.py).
    """
    shift = float(np.linalg.norm(after[:3, 3] - before[:3, 3]))
    turn = counted_rotation(before[:3, :3].T @ after[:3, :3], symmetry)
    return shift, float(np.degrees(turn))


def push_vector(name: str) -> np.ndarray:
    """Unit world-frame direction of the named push (``"+x"`` ... ``"-z"``)."""
    return np.asarray(_AXES[name], float)


def push(world: World, held: Snapshot, name: str, accel: float,
         steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Restore ``held``, push the object with m*a along ``name`` without gravity for ``steps``.

    Returns the palm-from-object transforms before and after the push; gravity stays off.
    """
    world.restore(held)
    world.set_gravity(False)
    before = relative_pose(world)
    world.step(steps, object_force=world.object_mass() * accel * push_vector(name))
    return before, relative_pose(world)


def disturbance_test(world: World, held: Snapshot, accel: float, steps: int,
                     max_displacement: float, max_rotation: float,
                     directions: tuple[str, ...] = DIRECTIONS,
                     symmetry: Symmetry = NO_SYMMETRY) -> dict[str, DirectionResult]:
    """Push the held object along each direction; returns the motion per direction.

    Rotation about the object's axis of ``symmetry`` is not counted (sim/symmetry.py).
    """
    results = {}
    try:
        for name in directions:
            shift, turn = motion_between(*push(world, held, name, accel, steps), symmetry)
            held_here = within_limits(shift, turn, max_displacement, max_rotation)
            results[name] = DirectionResult(shift, turn, held_here)
    finally:
        world.set_gravity(True)
    return results
