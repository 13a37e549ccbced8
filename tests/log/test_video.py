"""VideoWriter: tiny-renderer frames to an mp4 that OpenCV reads back."""

import cv2
import numpy as np
import pytest

from graspsim.errors import GraspSimError
from graspsim.log import VideoWriter
from graspsim.scene import load_object
from graspsim.sim.bullet import connect_direct
from graspsim.sim.bullet import pybullet as p
from graspsim.sim.render import camera_image


def test_rendered_frames_round_trip(tmp_path):
    obj = load_object("box_70", write_urdf=False)
    client = connect_direct()
    frames = []
    try:
        p.createMultiBody(0, p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client),
                          physicsClientId=client)
        body = p.loadURDF(str(obj.urdf_path), [0, 0, 0.3], obj.rest_pose[1],
                          physicsClientId=client)
        p.setGravity(0, 0, -9.81, physicsClientId=client)
        for _ in range(8):
            for _ in range(10):
                p.stepSimulation(physicsClientId=client)
            frames.append(camera_image(client, [0, 0, 0.1], 0.6, width=160, height=120))
        assert p.getBasePositionAndOrientation(body, physicsClientId=client)[0][2] < 0.3
    finally:
        p.disconnect(client)
    assert not np.array_equal(frames[0], frames[-1])  # the box fell: frames differ
    path = tmp_path / "out.mp4"
    with VideoWriter(path, fps=24) as video:
        for f in frames:
            video.write(f)
    assert video.frames == 8
    cap = cv2.VideoCapture(str(path))
    read = []
    while True:
        ok, bgr = cap.read()
        if not ok:
            break
        read.append(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB))
    cap.release()
    assert len(read) == 8 and read[0].shape == (120, 160, 3)
    assert np.mean(np.abs(read[-1].astype(int) - frames[-1].astype(int))) < 12


def test_bad_frame(tmp_path):
    with VideoWriter(tmp_path / "x.mp4") as video, pytest.raises(GraspSimError):
        video.write(np.zeros((4, 4)))
