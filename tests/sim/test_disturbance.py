"""The six-direction disturbance test: each push goes the named way, and it decides outcomes."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.hands import load_hand
from graspsim.scene import load_object
from graspsim.sim.disturbance import disturbance_test, push, push_vector
from graspsim.sim.request import trial_in
from graspsim.sim.results import DIRECTIONS
from graspsim.sim.trial import TrialConfig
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
    """BH3 cylindrical on can_66 holds at 1 g (test_trial) but under 10 g (BODex's 10 m g) the
    can is pushed 17-23 mm toward the open side of the grasp, seeds 0-9, turning about its own
    axis as it goes. Counting that turn (no symmetry rule), >= 9 of 10 are lost under -x; with
    the symmetry rule (issue 12) only the displacement decides: 3 of 10 pass 20 mm."""
    counted, symmetric, lifts = [], [], []
    with World() as world:
        world.add_hand(load_hand("bh3"))
        world.add_object(load_object("can_66"))
        for seed in range(10):
            raw = trial_in(world, "cylindrical", "rule", seed=seed,
                            config=TrialConfig(accel=98.1, symmetric_rotation=False))
            counted.append(raw.reason)
            lifts.append(raw.lift_displacement)
            if raw.reason == "lost_under_-x":
                minus, plus = raw.directions["-x"], raw.directions["+x"]
                assert not minus.held and (minus.rotation >= 15 or minus.displacement >= 0.02)
                assert plus.held  # the other side of the same grasp withstands it
            result = trial_in(world, "cylindrical", "rule", seed=seed,
                              config=TrialConfig(accel=98.1))
            symmetric.append(result.reason)
            minus = result.directions["-x"]
            assert minus.displacement > 0.015  # pushed well out in every seed
            assert (result.reason == "lost_under_-x") == (minus.displacement >= 0.02)
            assert minus.rotation <= raw.directions["-x"].rotation + 1e-6
    assert max(lifts) < 0.02  # the lift alone would have passed
    assert counted.count("lost_under_-x") >= 9, counted
    assert 2 <= symmetric.count("lost_under_-x") < counted.count("lost_under_-x"), symmetric
