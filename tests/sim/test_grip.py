"""Soft-finger and grip-force mechanics, measured on a two-pad pinch rig against the formulas."""

import contextlib

import numpy as np
import pytest

from graspsim.hands import load_hand
from graspsim.scene import load_object
from graspsim.sim.grip import finger_force, grip_forces
from graspsim.sim.pinch_rig import PinchRig, combined_lateral, combined_spinning
from graspsim.sim.world import World


def test_pybullet_combination_rules_as_stated():
    assert combined_lateral(1.0, 0.8) == pytest.approx(0.8)
    assert combined_spinning(0.003, 1.0, 0.001, 0.8) == pytest.approx(0.003 * 0.8 + 0.001)


@pytest.mark.parametrize("normal, spinning", [(2.0, 0.0025), (5.0, 0.005)])
def test_torsion_holds_below_and_slips_just_above_the_soft_finger_limit(normal, spinning):
    """Slip onset under a ramped torque about the pinch axis lies within 10 % above
    2 * gamma * N (gamma = s_pad * mu_plate + s_plate * mu_pad); measured 3-7 % above."""
    rig = PinchRig(normal_force=normal, pad_spinning=spinning)
    limit = rig.torsion_limit()
    slip = rig.slip_load("torque", rate=limit / 2.0)
    assert limit <= slip <= 1.1 * limit, (slip, limit)


def test_torsion_limit_scales_with_the_normal_force_and_vanishes_without_spinning_friction():
    weak = PinchRig(normal_force=2.0).slip_load("torque", rate=0.005)
    strong = PinchRig(normal_force=6.0).slip_load("torque", rate=0.015)
    assert strong / weak == pytest.approx(3.0, rel=0.1)
    hard = PinchRig(normal_force=5.0, pad_spinning=0.0)  # point contacts: no torsion
    assert hard.slip_load("torque", rate=0.05) < 0.05 * PinchRig(normal_force=5.0).torsion_limit()


def test_tangential_load_slips_just_above_mu_n():
    rig = PinchRig(normal_force=5.0)
    limit = rig.tangential_limit()  # 2 * 0.8 * 5 = 8 N
    slip = rig.slip_load("force", rate=limit / 2.0)
    assert limit <= slip <= 1.1 * limit, (slip, limit)
    slick = PinchRig(normal_force=5.0, plate_friction=0.0)  # friction 0: slips at once
    assert slick.slip_load("force", rate=4.0) < 0.05 * limit


def test_finger_force_formula():
    # 20 g bead, 1 g load, mu 0.8, two fingers, safety 2: 2 * 0.02 * 19.62 / 1.6
    assert finger_force(0.02, 9.81, 0.8, 2, 2.0) == pytest.approx(0.4905)
    assert finger_force(0.02, 9.81, 0.0, 2, 2.0) == 0.0


@contextlib.contextmanager
def _sah_closed_on_the_card():
    """A world whose SAH has closed its rule lateral pinch on the card until the stall."""
    from graspsim.sim import control
    from graspsim.sim.planner import plan_grasp

    with World() as world:
        world.add_hand(load_hand("sah"))
        world.add_object(load_object("card"))
        world.reset()
        plan = plan_grasp(world, "lateral_pinch")
        world.reset()
        world.teleport_hand(plan.palm_position, plan.palm_orientation)
        world.set_joint_positions(plan.preshape)
        control.close_until_stall(world, plan.closed, max_steps=192)
        yield world


def test_grip_forces_stay_far_below_full_effort_on_a_light_pinch():
    """SAH lateral pinch of the 60 g card: the squeeze torques follow F * arm, well below the
    motor limits (the old squeeze drove them to the limit)."""

    with _sah_closed_on_the_card() as world:
        grip = grip_forces(world, 9.81, safety=2.0)
        effort = np.array([j.effort for j in world.hand.joints])
    assert grip.touching, "the pinch touches the card"
    assert grip.finger_force == pytest.approx(
        finger_force(0.06, 9.81, 0.8, len(grip.touching), 2.0))
    assert np.all(grip.forces <= effort + 1e-12)
    assert np.all(grip.forces >= 0.05 * effort - 1e-12)
    assert grip.forces.sum() < 0.5 * effort.sum()


def test_a_finger_touching_at_several_points_presses_with_its_force_once():
    """The SAH's card pinch: a finger touching at k points shares its force F among them, so
    each joint's torque limit is F times the *mean* moment arm of its finger's contacts (plus
    the holding floor and 1.5 x the gravity torque), not F at every point (k times too hard)."""
    from graspsim.sim.grip import gravity_torques

    with _sah_closed_on_the_card() as world:
        grip = grip_forces(world, 9.81, safety=2.0)
        hand = world.hand
        links = hand.finger_chains()
        contacts = [c for c in world.contacts() if c.link in links]
        per_finger: dict[str, list] = {}
        for c in contacts:
            per_finger.setdefault(links[c.link][0], []).append(c)
        effort = np.array([j.effort for j in hand.joints])
        expected = effort * 0.05 + gravity_torques(world) * 1.5
        axes, names = world.joint_axes(), world.joint_names
        for points in per_finger.values():
            for c in points:
                for j in links[c.link][1]:
                    if j not in names:
                        continue
                    origin, axis = axes[j]
                    arm = float(np.linalg.norm(np.cross(c.position - origin, axis)))
                    expected[names.index(j)] += grip.finger_force / len(points) * arm
    assert max(len(p) for p in per_finger.values()) >= 2, "a finger touches at 2+ points"
    assert grip.forces == pytest.approx(np.minimum(expected, effort), rel=1e-9, abs=1e-12)
