"""The rotation rule that respects an object's symmetry: pure maths and a spinning ball."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.model.geometry import Geometry
from graspsim.scene import load_object
from graspsim.sim.disturbance import motion_between
from graspsim.sim.symmetry import (
    NO_SYMMETRY,
    Symmetry,
    counted_rotation,
    symmetry_of,
    symmetry_of_parts,
)
from graspsim.sim.world import World

Z = Symmetry("axis", (0.0, 0.0, 1.0))


def _deg(r):
    return np.degrees(counted_rotation(r.as_matrix(), Z))


def test_twist_about_the_axis_does_not_count_but_tilt_does():
    assert _deg(Rotation.from_euler("z", 70, degrees=True)) == pytest.approx(0.0, abs=1e-9)
    assert _deg(Rotation.from_euler("x", 20, degrees=True)) == pytest.approx(20.0)
    # twist then tilt: only the tilt remains
    both = Rotation.from_euler("x", 12, degrees=True) * Rotation.from_euler("z", 80, degrees=True)
    assert _deg(both) == pytest.approx(12.0, abs=1e-6)
    assert np.degrees(counted_rotation(both.as_matrix(), NO_SYMMETRY)) > 80
    assert counted_rotation(both.as_matrix(), Symmetry("sphere")) == 0.0


def test_symmetry_read_from_the_shape():
    assert symmetry_of(load_object("sphere_25")).kind == "sphere"
    pen = symmetry_of(load_object("pen_cap"))
    assert pen.kind == "axis" and pen.axis == pytest.approx((0.0, 0.0, 1.0))
    assert symmetry_of(load_object("box_70")) == NO_SYMMETRY
    assert symmetry_of(load_object("key_plate")) == NO_SYMMETRY
    # a handle: two coaxial cylinders is a body of revolution, off-axis ones are not
    coaxial = [Geometry("cylinder", (0, 0, 0), (0, 0, 0), radius=0.01, length=0.1),
               Geometry("cylinder", (0, 0, 0.06), (0, 0, 0), radius=0.02, length=0.02)]
    assert symmetry_of_parts(coaxial).kind == "axis"
    shifted = [coaxial[0], Geometry("cylinder", (0.01, 0, 0.06), (0, 0, 0), radius=0.02,
                                    length=0.02)]
    assert symmetry_of_parts(shifted) == NO_SYMMETRY
    spheres = [Geometry("sphere", (0, 0, 0), radius=0.01), Geometry("sphere", (0, 0, 0.03),
                                                                        radius=0.01)]
    assert symmetry_of_parts(spheres).kind == "axis"  # a dumbbell along z


def test_a_t_handle_turning_about_its_stem_has_turned():
    """Two round parts on crossed axes (a T handle) are no body of revolution: a turn about
    the stem counts in full against the rotation limit."""
    stem = Geometry("cylinder", (0, 0, 0), (0, 0, 0), radius=0.01, length=0.1)
    bar = Geometry("cylinder", (0, 0, 0.05), (np.pi / 2, 0, 0), radius=0.008, length=0.08)
    tee = symmetry_of_parts([stem, bar])
    assert tee == NO_SYMMETRY
    turn = Rotation.from_euler("z", 30, degrees=True).as_matrix()
    assert np.degrees(counted_rotation(turn, tee)) == pytest.approx(30.0)
    tilted = Geometry("cylinder", (0, 0, 0.05), (0.3, 0, 0), radius=0.008, length=0.08)
    assert symmetry_of_parts([stem, tilted]) == NO_SYMMETRY


def test_a_ball_spinning_in_place_has_not_moved():
    """A bead spun about z on the table turns far past 15 degrees but stays put: with its
    symmetry it counts as not rotated; without, as rotated."""
    obj = load_object("sphere_25")
    with World() as world:
        world.add_object(obj, friction=(0.8, 0.0, 0.0))  # no torsional drag on the table
        world.step(24)
        before = world.object_matrix()
        world._call(__import__("pybullet").resetBaseVelocity, world.object_id, [0, 0, 0],
                    [0, 0, 20.0])
        world.step(60)
        after = world.object_matrix()
    shift, turn = motion_between(before, after, symmetry_of(obj))
    _, raw = motion_between(before, after)
    assert shift < 0.002 and raw > 30.0
    assert turn == 0.0
