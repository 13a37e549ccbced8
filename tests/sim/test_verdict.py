"""Verdict boundaries: the pure functions that turn measured motion into held / lost."""

import pytest

from graspsim.sim.results import DIRECTIONS, DirectionResult
from graspsim.sim.trial import TrialConfig
from graspsim.sim.verdict import disturbance_verdict, lift_verdict, within_limits

LIMITS = TrialConfig()  # 2 cm, 15 degrees


@pytest.mark.parametrize("displacement, rotation, held", [
    (0.019, 5.0, True), (0.021, 5.0, False),   # either side of 2 cm
    (0.005, 14.0, True), (0.005, 16.0, False),  # either side of 15 degrees
    (0.020, 0.0, False), (0.0, 15.0, False),    # a limit reached counts as lost
    (0.0, 0.0, True), (0.021, 16.0, False),
])
def test_within_limits_on_both_sides_of_each_limit(displacement, rotation, held):
    assert within_limits(displacement, rotation, LIMITS.max_displacement,
                         LIMITS.max_rotation_deg) is held


@pytest.mark.parametrize("displacement, rotation, contact, reason", [
    (0.019, 14.0, True, None),
    (0.021, 14.0, True, "slipped_in_lift"),
    (0.019, 16.0, True, "slipped_in_lift"),
    (0.001, 1.0, False, "slipped_in_lift"),  # still, but nothing touches it: dropped
])
def test_lift_verdict(displacement, rotation, contact, reason):
    assert lift_verdict(displacement, rotation, contact, LIMITS.max_displacement,
                        LIMITS.max_rotation_deg) == reason


def test_lift_limits_come_from_the_arguments():
    assert lift_verdict(0.03, 1.0, True, 0.05, 15.0) is None
    assert lift_verdict(0.03, 1.0, True, 0.02, 15.0) == "slipped_in_lift"
    assert lift_verdict(0.01, 25.0, True, 0.02, 30.0) is None


def _directions(lost=()):
    return {d: DirectionResult(0.03 if d in lost else 0.001, 1.0, d not in lost)
            for d in DIRECTIONS}


def test_disturbance_verdict_names_the_first_lost_direction():
    assert disturbance_verdict(_directions()) is None
    for d in DIRECTIONS:
        assert disturbance_verdict(_directions(lost=(d,))) == f"lost_under_{d}"
    assert disturbance_verdict(_directions(lost=("-y", "+x"))) == "lost_under_+x"


def test_a_direction_that_did_not_run_is_not_a_pass():
    partial = _directions()
    del partial["-z"]
    assert disturbance_verdict(partial) == "lost_under_-z"
    assert disturbance_verdict({}) == "lost_under_+x"
