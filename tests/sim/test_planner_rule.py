"""rule_plan (numpy kinematics) against the world-based plan it replaced, on every shipped case."""

import os
import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.hands import load_hand
from graspsim.scene import list_objects, load_object
from graspsim.sim.planner import (
    APPROACH,
    _align,
    _thumb_index,
    _unit,
    approach_rule,
    default_postures,
    moving_fingers,
    plan_grasp,
    rule_plan,
)
from graspsim.sim.world import World

HANDS = ("human", "bh3", "sah")


def world_plan(world, obj, grasp_type, preshape=None, closed=None):
    """The plan as plan_grasp computed it before rule_plan (a copy, kept as the reference).

    The hand is teleported to the palm frame at the origin and read back from pybullet; the
    object's axes are the world's, its centre its declared com.
    """
    hand = world.hand
    d_pre, d_closed = default_postures(hand, grasp_type)
    preshape = d_pre if preshape is None else preshape
    closed = d_closed if closed is None else closed
    rule = approach_rule(hand, grasp_type)
    world.teleport_hand(np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))
    world.set_joint_positions(closed)
    closed_tips = np.array(list(world.fingertip_positions().values()))
    links = world.link_positions()
    loops = np.array([np.mean([links[hand.joint(j).child] for j in f.joints] + [closed_tips[k]],
                              axis=0) for k, f in enumerate(hand.fingers)])
    fingers = moving_fingers(hand, preshape, closed)
    thumb = _thumb_index(hand)
    if fingers == [thumb]:
        world.set_joint_positions(hand.poses["zero"])
        straight = np.array(list(world.fingertip_positions().values()))
        centroid = np.delete(straight, thumb, axis=0).mean(axis=0)
    world.set_joint_positions(preshape)
    tips = np.array(list(world.fingertip_positions().values()))
    if fingers != [thumb]:
        centroid = tips[fingers].mean(axis=0)
    a = _unit(np.asarray(hand.approach_axis, dtype=float))
    f = centroid - a * (centroid @ a)
    if np.linalg.norm(f) < 1e-6:
        f = tips.mean(axis=0) - a * (tips.mean(axis=0) @ a)
    f = _unit(f)
    w = np.cross(a, f)
    others = [k for k in fingers if k != thumb] or [k for k in range(len(tips)) if k != thumb]
    squeeze = tips[others].mean(axis=0) - tips[thumb] if others else w

    rest_xyz, rest_quat = obj.rest_pose
    verts = Rotation.from_quat(rest_quat).apply(obj.trimesh().vertices) + np.asarray(rest_xyz)
    lo, hi = verts.min(axis=0), verts.max(axis=0)
    ext = hi - lo
    centre = (lo + hi) / 2.0
    com = Rotation.from_quat(rest_quat).apply(np.asarray(obj.com)) + np.asarray(rest_xyz)
    long_axis = np.eye(3)[int(np.argmax(ext))]
    thin_h = np.eye(3)[int(np.argmin(ext[:2]))]
    side = rule.side
    if side == "auto":
        side = "side" if ext[2] > 1.3 * max(ext[0], ext[1]) else "top"
    if side == "top":
        d = np.array([0.0, 0.0, -1.0])
    else:
        horiz = long_axis.copy()
        horiz[2] = 0.0
        if np.linalg.norm(horiz) < 1e-6:
            d = np.array([-1.0, 0.0, 0.0])
        else:
            d = -_unit(np.cross([0.0, 0.0, 1.0], horiz))
    if rule.orient == "spread_long":
        target_axis = long_axis if abs(long_axis @ d) < 0.9 else np.eye(3)[0]
        rot = _align(a, w, d, target_axis)
        if (rot @ (tips[thumb] - tips.mean(axis=0)))[2] < -1e-6:
            rot = _align(a, -w, d, target_axis)
    elif rule.orient == "spread_thin":
        rot = _align(a, w, d, thin_h)
    elif rule.orient == "fingers_down":
        rot = _align(a, f, d, np.array([0.0, 0.0, -1.0]))
    elif rule.orient == "squeeze_thin":
        rot = _align(a, squeeze, d, thin_h)
    else:  # palm_up
        across = np.cross([0.0, 0.0, 1.0], long_axis)
        if np.linalg.norm(across) < 1e-6:
            across = np.array([-1.0, 0.0, 0.0])
        rot = _align(a, f, np.array([0.0, 0.0, 1.0]), -across)
    if rule.flip:
        rot = Rotation.from_rotvec(np.pi * d).as_matrix() @ rot
    if rule.tilt:
        rot = Rotation.from_rotvec(rule.tilt * (rot @ w)).as_matrix() @ rot
    target = com.copy() if rule.target == "com" else centre.copy()
    if rule.target == "top":
        target[2] = hi[2] - min(rule.top_depth, ext[2] / 2.0)
    if rule.reach == "tips" and thumb in fingers and others:
        middle = 0.5 * (tips[thumb] + tips[others].mean(axis=0))
    else:
        middle = rule.along_fingers * 2.0 * loops[others].mean(axis=0)
    if rule.reach == "tips":
        depth = float(middle @ a) + rule.clearance
    else:
        half = 0.5 * float(np.abs(ext) @ np.abs(d)) if rule.target == "com" else 0.0
        depth = half + rule.clearance
    in_palm = middle - a * float(middle @ a) + a * depth
    if rule.offset is not None:
        in_palm = np.asarray(rule.offset, dtype=float)
    palm = target - rot @ in_palm
    if rule.move == "down":
        d = np.array([0.0, 0.0, -1.0])
    elif rule.move == "fingers":
        d = _unit(rot @ f)
    return preshape, closed, palm, Rotation.from_matrix(rot), d, rule.standoff


def _angle_deg(q, rot):
    return float(np.degrees((Rotation.from_quat(q).inv() * rot).magnitude()))


@pytest.fixture(scope="module", params=HANDS)
def hand_world(request):
    with World() as world:
        world.add_hand(load_hand(request.param))
        yield world


def test_rule_plan_matches_the_world_based_plan_on_every_shipped_case(hand_world):
    hand = hand_world.hand
    cases = 0
    for name in list_objects():
        obj = load_object(name)
        for grasp in obj.grasp_types:
            pre, closed, palm, rot, d, standoff = world_plan(hand_world, obj, grasp)
            plan = rule_plan(hand, obj, grasp)
            where = f"{hand.name}/{name}/{grasp}"
            assert np.linalg.norm(plan.palm_position - palm) < 1e-3, where
            assert _angle_deg(plan.palm_orientation, rot) < 0.5, where
            assert np.linalg.norm(plan.approach - d) < 1e-6, where
            assert plan.standoff == standoff, where
            assert plan.preshape == pre and plan.closed == closed, where
            cases += 1
    assert cases == 12  # every shipped object's suited types (this hand has all five)


def test_given_postures_are_planned_with_and_kept(hand_world):
    hand = hand_world.hand
    obj = load_object("can_66")
    pre, closed = default_postures(hand, "cylindrical")
    opened = {k: 0.5 * v for k, v in pre.items()}
    shut = {k: 0.8 * v for k, v in closed.items()}
    ref = world_plan(hand_world, obj, "cylindrical", opened, shut)
    plan = rule_plan(hand, obj, "cylindrical", preshape=opened, closed=shut)
    assert plan.preshape == opened and plan.closed == shut
    assert np.linalg.norm(plan.palm_position - ref[2]) < 1e-6
    assert _angle_deg(plan.palm_orientation, ref[3]) < 1e-3
    # the postures matter: the default plan's palm sits elsewhere
    default = rule_plan(hand, obj, "cylindrical")
    assert np.linalg.norm(default.palm_position - plan.palm_position) > 1e-4


def test_plan_grasp_is_rule_plan_and_leaves_the_world_as_it_was():
    hand, obj = load_hand("sah"), load_object("handle_bar")
    with World() as world:
        world.add_hand(hand)
        world.add_object(obj)
        world.reset()
        before = (world.palm_matrix(), world.joint_array(), world.object_matrix())
        plan = plan_grasp(world, "hook")
        after = (world.palm_matrix(), world.joint_array(), world.object_matrix())
    for b, a in zip(before, after, strict=True):
        np.testing.assert_array_equal(a, b)
    ref = rule_plan(hand, obj, "hook")
    np.testing.assert_allclose(plan.palm_position, ref.palm_position, atol=1e-12)
    np.testing.assert_allclose(plan.palm_orientation, ref.palm_orientation, atol=1e-12)


def test_unknown_grasp_type_is_refused():
    from graspsim.errors import UnknownNameError

    with pytest.raises(UnknownNameError):
        rule_plan(load_hand("bh3"), load_object("can_66"), "tripod")
    assert "tripod" not in APPROACH


def test_rule_plan_needs_no_simulator():
    code = ("import sys\n"
            "from graspsim.hands import load_hand\n"
            "from graspsim.scene import load_object\n"
            "from graspsim.sim.planner import rule_plan\n"
            "rule_plan(load_hand('bh3'), load_object('can_66'), 'cylindrical')\n"
            "assert 'pybullet' not in sys.modules, 'pybullet imported'\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    assert done.returncode == 0, done.stderr
