"""Still pictures with PyBullet's tiny renderer (CPU, headless)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graspsim.sim.bullet import connect_direct, load_urdf, pybullet, pybullet_data


def camera_image(client: int, target, distance: float, yaw: float = 35.0, pitch: float = -30.0,
                 width: int = 640, height: int = 480) -> np.ndarray:
    """An RGB image (H, W, 3) uint8 of the client's scene, orbit camera around ``target``."""
    view = pybullet.computeViewMatrixFromYawPitchRoll(
        cameraTargetPosition=list(target), distance=distance, yaw=yaw, pitch=pitch, roll=0,
        upAxisIndex=2)
    near = max(0.005, distance / 50)
    proj = pybullet.computeProjectionMatrixFOV(fov=45, aspect=width / height, nearVal=near,
                                               farVal=distance * 10)
    _, _, rgba, _, _ = pybullet.getCameraImage(
        width, height, view, proj, renderer=pybullet.ER_TINY_RENDERER,
        lightDirection=[0.4, -0.6, 1.0], shadow=1, physicsClientId=client)
    return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()


def render_urdf_on_table(urdf_path: str | Path | None, xyz, quat, extent: float,
                         width: int = 640, height: int = 480) -> np.ndarray:
    """Render one URDF body at a pose on the checkered ground plane (table top z = 0);
    ``urdf_path=None`` renders the empty table from the same camera (for comparison)."""
    client = connect_direct()
    try:
        pybullet.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client)
        load_urdf("plane.urdf", physicsClientId=client)
        if urdf_path is not None:
            load_urdf(str(urdf_path), list(xyz), list(quat), physicsClientId=client)
        target = (xyz[0], xyz[1], xyz[2] * 0.8)
        return camera_image(client, target, distance=2.0 * extent + 0.05,
                            width=width, height=height)
    finally:
        pybullet.disconnect(client)
