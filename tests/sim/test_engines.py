"""The engine interface and the MuJoCo engine: the same worlds, trials and verdicts in both."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from graspsim.errors import UnknownNameError
from graspsim.hands import load_hand
from graspsim.scene import load_object
from graspsim.sim.engine import ENGINES, check_engine
from graspsim.sim.engines import open_world
from graspsim.sim.request import TrialRequest, TrialRunner, run_resolved

pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def worlds():
    out = {}
    for engine in ENGINES:
        w = open_world(engine)
        w.add_hand(load_hand("sah"))
        w.add_object(load_object("can_66"))
        out[engine] = w
    yield out
    for w in out.values():
        w.close()


def test_unknown_engine_is_refused_with_the_known_ones():
    with pytest.raises(UnknownNameError, match="mujoco"):
        check_engine("bullet")
    with pytest.raises(UnknownNameError):
        TrialRequest("sah", "can_66", "cylindrical", 0, engine="physx")


def test_replay_command_names_a_non_default_engine():
    assert "--engine mujoco" in TrialRequest("sah", "can_66", "cylindrical", 3,
                                             engine="mujoco").replay_command()
    assert "--engine" not in TrialRequest("sah", "can_66", "cylindrical", 3).replay_command()


def test_both_engines_place_every_link_alike(worlds):
    hand = worlds["pybullet"].hand
    q = hand.posture("closed") if "closed" in hand.poses else hand.upper * 0.5
    for w in worlds.values():
        w.teleport_hand(np.array([0.1, -0.05, 0.4]), np.array([0.3, 0.1, 0.2, 0.927]) /
                        np.linalg.norm([0.3, 0.1, 0.2, 0.927]))
        w.set_joint_positions(q)
    a, b = worlds["pybullet"], worlds["mujoco"]
    links_a, links_b = a.link_positions(), b.link_positions()
    assert set(links_a) == set(links_b)
    for name in links_a:
        np.testing.assert_allclose(links_a[name], links_b[name], atol=1e-6)
    for name, (origin, _) in a.joint_axes().items():  # (pybullet's axis of thumb.roll, whose
        # child link has a rotated inertial frame, differs: see the engine branch's report)
        np.testing.assert_allclose(b.joint_axes()[name][0], origin, atol=1e-6)
    np.testing.assert_allclose(a.palm_matrix(), b.palm_matrix(), atol=1e-6)
    tips_a, tips_b = a.fingertip_positions(), b.fingertip_positions()
    for f in tips_a:
        np.testing.assert_allclose(tips_a[f], tips_b[f], atol=1e-6)
    np.testing.assert_allclose(a.object_matrix(), b.object_matrix(), atol=1e-6)
    assert a.object_mass() == pytest.approx(b.object_mass())
    assert a.link_masses(["index_distal"]) == pytest.approx(b.link_masses(["index_distal"]))


def test_mujoco_couplings_follow_their_leaders(worlds):
    w = worlds["mujoco"]
    hand = w.hand
    assert hand.couplings, "the SAH has coupled joints"
    w.reset()
    w.teleport_hand(np.array([0.0, 0.0, 0.5]), np.array([0.0, 0.0, 0.0, 1.0]))
    w.set_joint_targets(hand.upper * 0.6)
    w.step(240)
    q = w.joint_positions()
    for follower, c in hand.couplings.items():
        assert q[c.follows] > 0.3  # the leader moved
        assert q[follower] == pytest.approx(c.ratio * q[c.follows] + c.offset, abs=0.05)


def test_mujoco_joints_close_at_their_velocity_limit(worlds):
    w = worlds["mujoco"]
    w.reset()
    w.teleport_hand(np.array([0.0, 0.0, 0.5]), np.array([0.0, 0.0, 0.0, 1.0]))
    w.set_joint_positions(w.hand.lower)
    w.set_joint_targets(w.hand.upper)
    w.step(12)
    speed = np.abs(w.joint_velocities())
    limits = np.array([j.velocity for j in w.hand.joints])
    leaders = [i for i, n in enumerate(w.joint_names) if n not in w.hand.couplings]
    assert np.all(speed[leaders] <= limits[leaders] * 1.15)  # damping, not a hard cap
    assert np.max(speed[leaders] / limits[leaders]) > 0.9  # saturated motors run at the limit


def _still_in_free_space(w) -> int:
    """Reset ``w`` with gravity off, the hand high above the table at mid-range, held there;
    returns the index of the joint the drive tests move (where reset leaves the hand depends
    on the tests before, as the module shares its worlds, and a finger on the table is
    pushed)."""
    w.reset()
    w.set_gravity(False)
    w.teleport_hand(np.array([0.0, 0.0, 0.5]), np.array([0.0, 0.0, 0.0, 1.0]))
    middle = (w.hand.lower + w.hand.upper) / 2.0
    w.set_joint_positions(middle)
    w.set_joint_targets(middle)
    w.step(4)
    return w.joint_names.index("index.inner")


def _step_response(w, move) -> np.ndarray:
    """Per-step progress (fraction of a small target step covered) of the palm or a joint."""
    k = _still_in_free_space(w)
    start = w.palm_pose()[0][2] if move == "palm" else w.joint_array()[k]
    size = 0.01 if move == "palm" else 0.02
    if move == "palm":
        xyz, quat = w.palm_target
        w.set_palm_target(xyz + np.array([0.0, 0.0, size]), quat)
    else:
        targets = w.joint_targets
        targets[k] += size
        w.set_joint_targets(targets)
    out = []
    for _ in range(8):
        w.step(1)
        now = w.palm_pose()[0][2] if move == "palm" else w.joint_array()[k]
        out.append((now - start) / size)
    w.set_gravity(True)
    return np.array(out)


@pytest.mark.parametrize("move, per_step", [("palm", 0.2), ("joint", 0.1)])
def test_drives_follow_pybullets_motor_law_in_both_engines(worlds, move, per_step):
    """A small target step: the palm covers 20 % of what is left each step, a joint 10 %
    (pybullet's velocity-level motor and constraint), in both engines alike."""
    responses = {e: _step_response(w, move) for e, w in worlds.items()}
    law = 1.0 - (1.0 - per_step) ** np.arange(1, 9)
    for engine, r in responses.items():
        np.testing.assert_allclose(r, law, atol=0.02, err_msg=engine)
    np.testing.assert_allclose(responses["mujoco"], responses["pybullet"], atol=0.01)


def test_a_joint_capped_far_below_its_effort_barely_moves_in_both_engines(worlds):
    """The torque cap in force (not the spec's effort) bounds what a drive can do."""
    for engine, w in worlds.items():
        free = _step_response(w, "joint")[-1]
        k = _still_in_free_space(w)
        start, targets = w.joint_array()[k], w.joint_targets
        targets[k] += 0.02
        w.set_joint_targets(targets, forces=np.full(len(targets), 1e-5))
        w.step(8)
        moved = (w.joint_array()[k] - start) / 0.02
        w.set_gravity(True)
        assert free > 0.5 and abs(moved) < 0.1 * free, (engine, free, moved)


def test_mujoco_palm_holds_its_target_under_load_up_to_its_cap(worlds):
    """The palm's drive has no static error below its cap (the hand's weight is carried
    without sag) and gives way above it."""
    w = worlds["mujoco"]
    w.reset()
    w.place_object((np.array([0.5, 0.5, 0.06]), np.array([0.0, 0.0, 0.0, 1.0])))
    xyz, quat = np.array([0.0, 0.0, 0.5]), np.array([0.0, 0.0, 0.0, 1.0])
    w.teleport_hand(xyz, quat)
    w.step(120)
    assert abs(w.palm_pose()[0][2] - 0.5) < 1e-4
    weight = sum(w.link_masses(list(w.hand.link_names))) * w.settings.gravity
    w.set_palm_target(xyz, quat, max_force=0.5 * weight)
    w.step(60)
    assert w.palm_pose()[0][2] < 0.5 - 0.01  # a cap below the weight cannot hold the hand


def test_mujoco_save_restore_returns_to_the_same_state(worlds):
    w = worlds["mujoco"]
    w.reset()
    w.set_joint_targets(w.hand.upper * 0.5)
    w.step(20)
    snap = w.save()
    w.step(30)
    after = w.joint_array()
    w.restore(snap)
    w.step(30)
    np.testing.assert_array_equal(w.joint_array(), after)


def _request(hand, obj, grasp, seed=0, engine="mujoco", plan="library"):
    return TrialRequest(hand, obj, grasp, seed, plan=plan, engine=engine)


def test_a_grasp_that_holds_in_pybullet_holds_in_mujoco_too():
    with TrialRunner() as runner:
        results = {e: runner.run(_request("sah", "box_70", "power", engine=e))
                   for e in ENGINES}
    for engine, r in results.items():
        assert r.success, (engine, r.reason)
        assert r.engine == engine
        assert sum(r.normal_force_per_link.values()) > 10.0  # squeezed, not just touching
    assert len(results["mujoco"].directions) == 6


def test_mujoco_contact_normals_point_into_the_object():
    with TrialRunner() as runner:
        request = _request("sah", "box_70", "power")
        runner.run(request)
        world = runner.world(request)  # still holding the box
        contacts = world.contacts()
        assert len(contacts) >= 3
        centre = world.object_com()
        for c in contacts:
            assert np.dot(c.normal, centre - c.position) > 0, c.link
            assert np.linalg.norm(c.normal) == pytest.approx(1.0)


def test_mujoco_fingers_sink_no_deeper_than_a_millimetre_or_two_into_a_held_object():
    """Contacts as hard as pybullet's: MuJoCo's default softness let the SAH's fingertips
    (9 mm capsules) sink 4-8 mm into a gripped can, pybullet's 0-1.4 mm."""
    with TrialRunner() as runner:
        request = _request("sah", "box_70", "power")
        runner.run(request)
        world = runner.world(request)
        d = world.data
        depths = [-d.contact[i].dist for i, _, _ in world._hand_object()]
        # pybullet's palm sinks 2-3 mm into the box under the grip, its fingertips 0-1 mm
        assert depths and max(depths) < 0.003 and float(np.median(depths)) < 0.0015, depths


def test_a_plan_that_misses_the_object_is_refused_in_both():
    with TrialRunner() as runner:
        for engine in ENGINES:
            request = _request("sah", "can_66", "cylindrical", engine=engine)
            resolved = runner.resolve(request)
            far = replace(resolved.plan, palm_position=resolved.plan.palm_position
                          + np.array([0.0, 0.0, 0.4]))
            r = run_resolved(request, runner.world(request), replace(resolved, plan=far))
            assert not r.success and r.reason == "no_contact", engine


def test_mujoco_trials_are_deterministic():
    with TrialRunner() as runner:
        a = runner.run(_request("bh3", "can_66", "cylindrical", seed=1))
        b = runner.run(_request("bh3", "can_66", "cylindrical", seed=1))
    drop = {"phases": None, "seconds": None}
    assert a.to_dict() | drop == b.to_dict() | drop


# measured to agree on the shipped plans (seed 0); the cases that disagree (the human bottle_60
# power, handle_bar hook and key_plate lateral pinch, the SAH key_plate lateral pinch, ...) are
# the ones the agreement report lists (README: A second physics engine)
@pytest.mark.parametrize("hand,obj,grasp", [("bh3", "can_66", "cylindrical"),
                                            ("sah", "box_70", "power")])
def test_verdicts_agree_between_engines(hand, obj, grasp):
    with TrialRunner() as runner:
        verdicts = {e: runner.run(_request(hand, obj, grasp, engine=e)) for e in ENGINES}
    assert verdicts["pybullet"].success == verdicts["mujoco"].success
    assert verdicts["pybullet"].reason == verdicts["mujoco"].reason


def test_mujoco_friction_override_reaches_the_contact_pairs(worlds):
    w = worlds["mujoco"]
    base = w.object_friction
    w.set_object_friction((0.3, base[1], base[2]))
    names = [w.model.pair(p).name for p in range(w.model.npair)]
    hand_pairs = [p for p, n in enumerate(names) if not n.startswith("table__")]
    assert np.allclose(w.model.pair_friction[hand_pairs, 0], 0.3 * w.settings.hand_friction)
    pads = [p for p, n in enumerate(names) if n.startswith("pad__")]
    links = [p for p, n in enumerate(names) if n.startswith("link__")]
    assert pads and links
    assert np.all(w.model.pair_friction[pads, 2] > w.model.pair_friction[links, 2].max())
    w.set_object_friction(base)


def test_mujoco_save_restore_in_a_loaded_grasp_returns_to_the_same_state():
    """Mid-grasp, under a load that works the contacts' friction, a restored state steps as the
    saved one did: the friction law's pair scales are part of the state."""
    with TrialRunner() as runner:
        request = _request("sah", "can_66", "cylindrical", seed=1)
        assert runner.run(request).success
        w = runner.world(request)
        push = np.array([0.0, 3.0, -2.0])
        w.step(10, object_force=push)
        snap = w.save()
        w.step(30, object_force=push)
        after = w.object_matrix()
        w.restore(snap)
        w.step(30, object_force=push)
        np.testing.assert_array_equal(w.object_matrix(), after)
