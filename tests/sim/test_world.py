"""World: readouts, couplings in PyBullet, snapshots re-sending targets, divergence detection."""

import numpy as np
import pytest

from graspsim.errors import DivergenceError
from graspsim.hands import load_hand
from graspsim.scene import load_object
from graspsim.sim.bullet import pybullet
from graspsim.sim.world import World


@pytest.fixture(scope="module")
def sah_world():
    with World() as world:
        world.add_hand(load_hand("sah"), (np.array([0.3, 0.0, 0.4]), np.array([0, 0, 0, 1.0])))
        world.add_object(load_object("can_66"))
        yield world


def test_readouts_are_named(sah_world):
    w = sah_world
    assert set(w.joint_positions()) == set(w.hand.joint_names)
    assert set(w.fingertip_positions()) == {f.name for f in w.hand.fingers}
    xyz, quat = w.object_pose()
    assert np.allclose(xyz, w.object.rest_pose[0], atol=1e-6)
    assert w.contacts() == [] and not w.has_contact()
    palm_xyz, _ = w.palm_pose()
    assert np.allclose(palm_xyz, [0.3, 0.0, 0.4], atol=1e-6)


def test_coupled_joints_track_their_leader(sah_world):
    w, hand = sah_world, sah_world.hand
    assert hand.couplings, "the SAH has coupled distal joints"
    leaders = {c.follows for c in hand.couplings.values()}
    posture = {n: 0.7 if n in leaders else 0.0 for n in hand.independent_joints}
    w.set_joint_targets(posture)
    w.step(240)
    q = w.joint_positions()
    for follower, c in hand.couplings.items():
        assert abs(q[c.follows] - 0.7) < 0.05
        assert abs(q[follower] - (c.ratio * q[c.follows] + c.offset)) < 0.03


def test_restore_resends_motor_and_palm_targets(sah_world):
    w = sah_world
    a = np.full(len(w.hand.independent_joints), 0.2)
    w.set_joint_targets(a)
    w.set_palm_target(np.array([0.3, 0.0, 0.4]), np.array([0, 0, 0, 1.0]))
    snap = w.save()
    w.set_joint_targets(np.zeros(len(a)))
    w.set_palm_target(np.array([0.3, 0.1, 0.5]), np.array([0, 0, 0, 1.0]))
    w.restore(snap)
    w.forget(snap)
    assert np.allclose(w.joint_targets, w.full_posture(a))
    w.step(120)
    assert np.allclose(w.palm_pose()[0], [0.3, 0.0, 0.4], atol=5e-3)
    assert np.max(np.abs(w.joint_array() - w.full_posture(a))) < 0.05


def test_object_through_table_raises_divergence(sah_world):
    w = sah_world
    w.place_object(((0.0, 0.0, -0.3), (0, 0, 0, 1.0)))
    with pytest.raises(DivergenceError, match="through the table"):
        w.step(1)
    w.place_object(w.object.rest_pose)


def test_runaway_velocity_raises_divergence(sah_world):
    w = sah_world
    w.place_object(w.object.rest_pose)
    pybullet.resetBaseVelocity(w.object_id, [0, 0, 80.0], [0, 0, 0], physicsClientId=w.client)
    with pytest.raises(DivergenceError, match="speed"):
        w.step(1)
    w.place_object(w.object.rest_pose)


def test_worlds_are_independent():
    with World() as a, World() as b:
        assert a.client != b.client
        a.add_object(load_object("ball_80"))
        b.add_object(load_object("ball_80"))
        a.place_object(((0, 0, 0.3), (0, 0, 0, 1.0)))
        a.step(24)
        b.step(24)
        assert a.object_com()[2] < 0.3 - 1e-3
        assert abs(b.object_com()[2] - 0.04) < 2e-3


def test_on_step_observer_is_called_after_each_step_call(sah_world):
    w = sah_world
    assert World.on_step is None and w.on_step is None
    seen = []
    w.on_step = lambda world: seen.append(world.steps)
    try:
        start = w.steps
        w.step(3)
        w.step(5)
        w.step(2, object_force=np.zeros(3))
    finally:
        w.on_step = None
    assert seen == [start + 3, start + 8, start + 10]
    w.step(1)
    assert len(seen) == 3
