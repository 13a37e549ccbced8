"""What decides a trial's outcome: pure functions of measured motion and contact, no physics.

A grasp holds while the object moves less than ``max_displacement`` (m) *and* turns less
than ``max_rotation_deg`` relative to the palm; a limit reached exactly counts as lost.
"""

from __future__ import annotations

from collections.abc import Mapping

from graspsim.sim.results import DIRECTIONS, DirectionResult


def within_limits(displacement: float, rotation_deg: float, max_displacement: float,
                  max_rotation_deg: float) -> bool:
    """True when both the displacement and the rotation stay under their limits."""
    return displacement < max_displacement and rotation_deg < max_rotation_deg


def lift_verdict(displacement: float, rotation_deg: float, in_contact: bool,
                 max_displacement: float, max_rotation_deg: float) -> str | None:
    """``None`` when the lifted object stayed put and touched; else ``"slipped_in_lift"``."""
    if in_contact and within_limits(displacement, rotation_deg, max_displacement,
                                    max_rotation_deg):
        return None
    return "slipped_in_lift"


def disturbance_verdict(directions: Mapping[str, DirectionResult]) -> str | None:
    """``None`` when every direction held; else ``lost_under_<first direction lost>``.

    A direction missing from ``directions`` counts as lost: a test that did not run did not
    pass.
    """
    for name in DIRECTIONS:
        result = directions.get(name)
        if result is None or not result.held:
            return f"lost_under_{name}"
    return None
