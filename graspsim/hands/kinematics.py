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
        self._chain = self._by_depth(hand, index)

    def _by_depth(self, hand: HandSpec, index: dict[str, int]) -> list[tuple]:
        """The joints in the order of their child link's depth (a parent before its
        children), each as (child, parent, q column or -1 for a fixed joint, M): M (3, 10)
        holds the origin rotation O, O K, O K K (K the axis's cross-product matrix) and the
        origin translation side by side, so that one product of the parent's rotation rows
        with M gives the child's rotation (Rodrigues: R O (I + sin K + (1 - cos) K K)) and
        origin offset at once."""
        link = {n: i for i, n in enumerate(self.link_names)}
        depth = {hand.palm_link: 0}
        for j in hand.all_joints:
            depth[j.child] = depth[j.parent] + 1
        chain = []
        for j in sorted(hand.all_joints, key=lambda j: depth[j.child]):
            origin = transform(j.origin_xyz, j.origin_rpy)
            o, k = origin[:3, :3], cross_matrix(j.axis)
            m = np.hstack([o, o @ k, o @ k @ k, origin[:3, 3:]])
            chain.append((link[j.child], link[j.parent],
                          index[j.name] if j.type != "fixed" else -1, m))
        return chain

    def link_frames(self, q: np.ndarray, root: tuple[np.ndarray, np.ndarray] | None = None
                    ) -> tuple[np.ndarray, np.ndarray]:
        """Rotations (..., L, 3, 3) and origins (..., L, 3) of every link (``link_names``
        order) in the palm-link frame, for q of shape (..., J) over joint_names; with
        ``root`` (rotations (..., 3, 3), origins (..., 3) of the palm link), in the frame
        the root is given in."""
        q = np.asarray(q, dtype=float)
        n = len(self.hand.joint_names)
        if q.shape[-1:] != (n,):
            raise ValueError(f"expected q of shape (..., {n}), got {q.shape}")
        batch = q.shape[:-1]
        flat = q.reshape(-1, n)
        rows = len(flat)
        n_links = len(self.link_names)
        # link-major while composing: each link's frames are one contiguous block
        rot = np.empty((n_links, rows, 3, 3))
        pos = np.empty((n_links, rows, 3))
        palm = self.link_names.index(self.hand.palm_link)
        if root is None:
            rot[palm], pos[palm] = np.eye(3), 0.0
        else:
            rot[palm] = np.broadcast_to(root[0], (*batch, 3, 3)).reshape(rows, 3, 3)
            pos[palm] = np.broadcast_to(root[1], (*batch, 3)).reshape(rows, 3)
        sin, cos = np.sin(flat), np.cos(flat)
        for child, parent, col, m in self._chain:
            out = (rot[parent].reshape(3 * rows, 3) @ m).reshape(rows, 3, 10)
            if col < 0:
                rot[child] = out[..., 0:3]
            else:  # R O + sin R O K + (1 - cos) R O K K
                s, c = sin[:, col, None, None], (1.0 - cos[:, col])[:, None, None]
                rot[child] = out[..., 0:3] + s * out[..., 3:6] + c * out[..., 6:9]
            pos[child] = pos[parent] + out[..., 9]
        rot = np.ascontiguousarray(np.moveaxis(rot, 0, 1))
        pos = np.ascontiguousarray(np.moveaxis(pos, 0, 1))
        return rot.reshape(*batch, n_links, 3, 3), pos.reshape(*batch, n_links, 3)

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

