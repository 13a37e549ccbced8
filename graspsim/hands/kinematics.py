"""Forward kinematics of any hand in numpy (batched; no simulator)."""

from __future__ import annotations

import numpy as np

from graspsim.hands.spec import HandSpec
from graspsim.model.transforms import axis_angle_matrices, transform


class HandKinematics:
    """Link poses and fingertip positions of a hand, the palm link at the identity."""

    def __init__(self, hand: HandSpec):
        self.hand = hand
        self.link_names = hand.link_names
        index = {n: i for i, n in enumerate(hand.joint_names)}
        self._steps = []  # (child, parent, fixed origin 4x4, axis, q index or -1)
        for j in hand.all_joints:
            q_index = index[j.name] if j.type != "fixed" else -1
            axis = np.asarray(j.axis, dtype=float)
            self._steps.append((j.child, j.parent, transform(j.origin_xyz, j.origin_rpy), axis,
                                q_index))
        self._tips = [(f.tip_link, np.array([*f.tip_point, 1.0])) for f in hand.fingers]

    def link_poses(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """World-from-link transforms (…, 4, 4) for q of shape (J,) or (N, J) over joint_names."""
        q = np.asarray(q, dtype=float)
        n = len(self.hand.joint_names)
        if q.shape[-1:] != (n,):
            raise ValueError(f"expected q of shape (..., {n}), got {q.shape}")
        batch = q.shape[:-1]
        eye = np.broadcast_to(np.eye(4), (*batch, 4, 4))
        poses = {self.hand.palm_link: eye}
        for child, parent, origin, axis, qi in self._steps:
            base = poses[parent] @ origin
            if qi < 0:
                poses[child] = base
                continue
            rot = np.broadcast_to(np.eye(4), (*batch, 4, 4)).copy()
            rot[..., :3, :3] = axis_angle_matrices(axis, q[..., qi])
            poses[child] = base @ rot
        return poses

    def fingertip_positions(self, q: np.ndarray) -> np.ndarray:
        """Fingertip points (…, n_fingers, 3) in the palm-link frame."""
        poses = self.link_poses(q)
        tips = [poses[link] @ point for link, point in self._tips]
        return np.stack(tips, axis=-2)[..., :3]

    def palm_frame(self) -> np.ndarray:
        """The declared palm frame (4x4) in the palm-link frame."""
        xyz, rpy = self.hand.palm_frame
        return transform(xyz, rpy)
