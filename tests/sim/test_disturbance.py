"""The six-direction disturbance test: each push goes the named way, and it decides outcomes."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.hands import load_hand
from graspsim.scene import load_object
from graspsim.sim.disturbance import disturbance_test, push, push_vector
from graspsim.sim.results import DIRECTIONS
from graspsim.sim.trial import TrialConfig, run_trial
from graspsim.sim.world import World

AXES = {"+x": [1, 0, 0], "-x": [-1, 0, 0], "+y": [0, 1, 0], "-y": [0, -1, 0],
        "+z": [0, 0, 1], "-z": [0, 0, -1]}


@pytest.fixture(scope="module")
def free_ball():
    """A ball floating well away from a turned hand: nothing but the push acts on it."""
    with World() as world:
        world.add_hand(load_hand("bh3"))
        world.add_object(load_object("ball_80"))
        palm = Rotation.from_euler("xyz", [30, -20, 70], degrees=True)
        world.teleport_hand(np.array([0.4, 0.3, 0.6]), palm.as_quat())
        world.place_object((np.array([0.0, 0.0, 0.4]), np.array([0.0, 0.0, 0.0, 1.0])))
        held = world.save()
        yield world, held, palm.as_matrix()
        world.forget(held)


def test_push_vectors_are_the_named_world_axes():
    for name in DIRECTIONS:
        np.testing.assert_array_equal(push_vector(name), AXES[name])


@pytest.mark.parametrize("name", DIRECTIONS)
def test_each_push_moves_a_free_object_along_its_axis_in_the_palm_frame(free_ball, name):
    world, held, palm = free_ball
    accel, steps = 9.81, 48
    before, after = push(world, held, name, accel, steps)
    world.set_gravity(True)
    moved = after[:3, 3] - before[:3, 3]  # in the palm frame
    expected = palm.T @ np.asarray(AXES[name], float)
    assert moved @ expected / np.linalg.norm(moved) > 0.999
    t = steps * world.settings.timestep  # free fall from rest under m*a: s = a t^2 / 2
    assert np.linalg.norm(moved) == pytest.approx(0.5 * accel * t**2, rel=0.1)


def test_disturbance_test_reports_a_free_object_as_lost_in_every_direction(free_ball):
    world, held, _ = free_ball
    results = disturbance_test(world, held, 9.81, 48, 0.02, 15.0)
    assert set(results) == set(DIRECTIONS)
    assert not any(r.held for r in results.values())
    assert all(r.displacement > 0.15 for r in results.values())
    weak = disturbance_test(world, held, 0.05, 48, 0.02, 15.0)  # 1 mm of drift: held
    assert all(r.held and r.displacement < 0.002 for r in weak.values())


def test_a_grasp_that_survives_the_lift_is_lost_under_a_ten_g_push():
    """BH3 cylindrical on can_66 holds at 1 g (test_trial) but the can turns out of the
    open side of the grasp under 10 g (BODex's 10 m g), seeds 0-9."""
    reasons, lifts = [], []
    with World() as world:
        world.add_hand(load_hand("bh3"))
        world.add_object(load_object("can_66"))
        for seed in range(10):
            result = run_trial(world, "cylindrical", seed=seed, config=TrialConfig(accel=98.1))
            reasons.append(result.reason)
            lifts.append(result.lift_displacement)
            if result.reason == "lost_under_-x":
                minus, plus = result.directions["-x"], result.directions["+x"]
                assert not minus.held and (minus.rotation >= 15 or minus.displacement >= 0.02)
                assert plus.held  # the other side of the same grasp withstands it
    assert max(lifts) < 0.02  # the lift alone would have passed
    assert reasons.count("lost_under_-x") >= 9, reasons
