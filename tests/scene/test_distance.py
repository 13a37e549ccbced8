"""The object distance field: what PyBullet measures for every shipped object, its normals."""

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from graspsim.scene import list_objects, load_object
from graspsim.scene.distance import ObjectDistanceField
from graspsim.sim.bullet import pybullet
from graspsim.sim.world import World

PROBE = 0.004  # m: radius of the probing sphere


def _near_surface(obj, n: int, scale: float, seed: int) -> np.ndarray:
    surface, _ = trimesh.sample.sample_surface(obj.trimesh(), n, seed=seed)
    xyz, quat = obj.rest_pose
    points = Rotation.from_quat(quat).apply(surface) + np.asarray(xyz)
    return points + np.random.default_rng(seed).normal(scale=scale, size=points.shape)


@pytest.mark.parametrize("name", list_objects())
def test_the_field_reads_what_pybullet_measures(name):
    """A small sphere's closest distance in PyBullet equals the field minus its radius within
    0.2 mm for 95 % of points up to 20 mm from the surface (exact but for PyBullet's own
    cylinder, up to 0.17 mm closer than the ideal one; none is off by more than 0.5 mm)."""
    obj = load_object(name)
    field = ObjectDistanceField(obj)
    points = _near_surface(obj, 150, 0.008, seed=3)
    mine, theirs = [], []
    with World() as world:
        world.add_object(obj)
        shape = pybullet.createCollisionShape(pybullet.GEOM_SPHERE, radius=PROBE,
                                              physicsClientId=world.client)
        probe = pybullet.createMultiBody(0, shape, physicsClientId=world.client)
        for p in points:
            pybullet.resetBasePositionAndOrientation(probe, p.tolist(), [0, 0, 0, 1],
                                                     physicsClientId=world.client)
            found = pybullet.getClosestPoints(probe, world.object_id, 0.05,
                                              physicsClientId=world.client)
            if found:
                d = min(c[8] for c in found)
                if d < 0.02:
                    theirs.append(d)
                    mine.append(float(field.distance(p[None], exact_below=0.03)[0]) - PROBE)
    error = np.abs(np.array(mine) - np.array(theirs))
    assert len(error) > 50
    assert np.percentile(error, 95) < 2e-4 and error.max() < 5e-4, np.sort(error)[-5:]


@pytest.mark.parametrize("name", ["box_70", "can_66", "bottle_60", "bag_handle", "handle_bar"])
def test_the_normal_is_the_fields_gradient_and_points_outward(name):
    obj = load_object(name)
    field = ObjectDistanceField(obj)
    points = _near_surface(obj, 200, 0.003, seed=4)
    d, normal = field(points)
    assert np.allclose(np.linalg.norm(normal, axis=1), 1.0)
    step = 1e-6
    numeric = np.stack([(field(points + step * e)[0] - d) / step for e in np.eye(3)], axis=1)
    agree = np.linalg.norm(numeric - normal, axis=1) < 1e-3
    assert agree.mean() > 0.97  # off only on a ridge, where two parts or faces tie
    # stepping along the normal changes the distance by the step
    moved = field(points + 1e-4 * normal)[0] - d
    assert np.mean(np.abs(moved - 1e-4) < 2e-6) > 0.97


def test_exact_distances_of_primitives_and_lower_bounds_of_hulls_farther_out():
    ball, can = load_object("ball_80"), load_object("can_66")
    f = ObjectDistanceField(ball, ((0, 0, 0), (0, 0, 0, 1)))
    assert f.distance(np.array([[0.1, 0.0, 0.0]]))[0] == pytest.approx(0.06)
    assert f.distance(np.array([[0.0, 0.0, 0.0]]))[0] == pytest.approx(-0.04)
    g = ObjectDistanceField(can, ((0, 0, 0), (0, 0, 0, 1)))
    # 1 mm of PyBullet's margin on a cylinder: 5 mm off its side reads 4 mm
    assert g.distance(np.array([[0.038, 0.0, 0.0]]))[0] == pytest.approx(0.004)
    bottle = ObjectDistanceField(load_object("bottle_60"))
    far = np.array([[0.2, 0.2, 0.3]])
    assert bottle.distance(far, exact_below=0.0)[0] <= bottle.distance(far, exact_below=1.0)[0]
