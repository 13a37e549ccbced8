"""Every shipped object loads in PyBullet and rests stably on a plane at its rest pose."""

import numpy as np
import pytest

from graspsim.assets import data_dir
from graspsim.scene import load_object
from graspsim.sim.bullet import connect_direct
from graspsim.sim.bullet import pybullet as p

FOLDERS = sorted(q.name for q in data_dir("objects").iterdir() if q.is_dir())


@pytest.mark.parametrize("name", FOLDERS)
def test_object_rests_on_the_table(name):
    obj = load_object(name, write_urdf=False)
    client = connect_direct()
    try:
        p.setGravity(0, 0, -9.81, physicsClientId=client)
        plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client)
        p.createMultiBody(0, plane, physicsClientId=client)
        xyz, quat = obj.rest_pose
        body = p.loadURDF(str(obj.urdf_path), xyz, quat, physicsClientId=client)
        dyn = p.getDynamicsInfo(body, -1, physicsClientId=client)
        assert np.isclose(dyn[0], obj.mass)
        assert np.isclose(dyn[1], obj.friction[0])  # lateral friction from the URDF <contact>
        for _ in range(240):  # 1 s at 240 Hz
            p.stepSimulation(physicsClientId=client)
        pos, q = p.getBasePositionAndOrientation(body, physicsClientId=client)
        lin, ang = p.getBaseVelocity(body, physicsClientId=client)
    finally:
        p.disconnect(client)
    # convex-mesh and URDF cylinder shapes carry PyBullet's 1 mm collision margin
    assert np.linalg.norm(np.subtract(pos, xyz)) < 0.003
    angle = 2 * np.arccos(min(1.0, abs(float(np.dot(q, quat)))))
    assert np.degrees(angle) < 1.0
    assert np.linalg.norm(lin) < 1e-2 and np.linalg.norm(ang) < 1e-1


@pytest.mark.parametrize("name", ["handle_bar", "bag_handle"])
def test_fingers_can_pass_under_a_hook_object(name):
    obj = load_object(name, write_urdf=False)
    client = connect_direct()
    try:
        xyz, quat = obj.rest_pose
        p.loadURDF(str(obj.urdf_path), xyz, quat, physicsClientId=client)

        def hits(z):  # a horizontal ray across the middle, like a finger sliding in
            return p.rayTest([0, -0.2, z], [0, 0.2, z], physicsClientId=client)[0][0] >= 0

        assert not any(hits(z) for z in np.linspace(0.012, 0.036, 7))
        assert hits(obj.size[2] - 0.004)  # the bar itself is there to hook
    finally:
        p.disconnect(client)
