"""Forward kinematics of any hand in numpy (batched; no simulator)."""

from __future__ import annotations

import numpy as np

from graspsim.hands.spec import HandSpec
from graspsim.model.transforms import cross_matrix, transform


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
        self._levels = self._by_depth(hand, index)

    def _by_depth(self, hand: HandSpec, index: dict[str, int]) -> list[tuple]:
        """The joints grouped by the depth of their child link, so that one batched product
        per depth (not per joint) composes the chain: (children, parents, origin rotations,
        origin translations, q columns (the zero column J for a fixed joint), K, K @ K)."""
        link = {n: i for i, n in enumerate(self.link_names)}
        depth = {hand.palm_link: 0}
        groups: dict[int, list] = {}
        for j in hand.all_joints:
            depth[j.child] = depth[j.parent] + 1
            groups.setdefault(depth[j.child], []).append(j)
        n_q = len(hand.joint_names)
        levels = []
        for d in sorted(groups):
            joints = groups[d]
            origins = np.array([transform(j.origin_xyz, j.origin_rpy) for j in joints])
            ks = np.array([cross_matrix(j.axis) for j in joints])
            levels.append((np.array([link[j.child] for j in joints]),
                           np.array([link[j.parent] for j in joints]),
                           origins[:, :3, :3], origins[:, :3, 3],
                           np.array([index[j.name] if j.type != "fixed" else n_q
                                     for j in joints]), ks, ks @ ks))
        return levels

    def link_frames(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Rotations (..., L, 3, 3) and origins (..., L, 3) of every link (``link_names``
        order) in the palm-link frame, for q of shape (..., J) over joint_names."""
        q = np.asarray(q, dtype=float)
        n = len(self.hand.joint_names)
        if q.shape[-1:] != (n,):
            raise ValueError(f"expected q of shape (..., {n}), got {q.shape}")
        batch = q.shape[:-1]
        flat = np.concatenate([q.reshape(-1, n), np.zeros((int(np.prod(batch, dtype=int)), 1))],
                              axis=1)  # the last column: a fixed joint's angle, 0
        rot = np.empty((len(flat), len(self.link_names), 3, 3))
        pos = np.empty((len(flat), len(self.link_names), 3))
        palm = self.link_names.index(self.hand.palm_link)
        rot[:, palm] = np.eye(3)
        pos[:, palm] = 0.0
        for children, parents, o_rot, o_pos, cols, k, kk in self._levels:
            angles = flat[:, cols][..., None, None]  # Rodrigues (model/transforms.cross_matrix)
            joint = np.eye(3) + np.sin(angles) * k + (1.0 - np.cos(angles)) * kk
            r_parent = rot[:, parents]
            pos[:, children] = pos[:, parents] + np.einsum("nkij,kj->nki", r_parent, o_pos)
            rot[:, children] = (r_parent @ o_rot) @ joint
        return (rot.reshape(*batch, len(self.link_names), 3, 3),
                pos.reshape(*batch, len(self.link_names), 3))

    def link_poses(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """World-from-link transforms (…, 4, 4) for q of shape (J,) or (N, J) over joint_names."""
        rot, pos = self.link_frames(q)
        m = np.zeros((*pos.shape[:-1], 4, 4))
        m[..., :3, :3] = rot
        m[..., :3, 3] = pos
        m[..., 3, 3] = 1.0
        return {name: m[..., i, :, :] for i, name in enumerate(self.link_names)}

    def fingertip_positions(self, q: np.ndarray) -> np.ndarray:
        """Fingertip points (…, n_fingers, 3) in the palm-link frame."""
        poses = self.link_poses(q)
        tips = [poses[link] @ point for link, point in self._tips]
        return np.stack(tips, axis=-2)[..., :3]

    def palm_frame(self) -> np.ndarray:
        """The declared palm frame (4x4) in the palm-link frame."""
        xyz, rpy = self.hand.palm_frame
        return transform(xyz, rpy)

