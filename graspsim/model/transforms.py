"""Rigid-transform helpers in numpy (URDF rpy convention: R = Rz(yaw) Ry(pitch) Rx(roll))."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def rpy_to_matrix(rpy: Sequence[float]) -> np.ndarray:
    """Rotation matrix of URDF roll-pitch-yaw angles (fixed axes x, y, z)."""
    r, p, y = (float(a) for a in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def matrix_to_rpy(rot: np.ndarray) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw of a rotation matrix (inverse of rpy_to_matrix)."""
    sp = -float(rot[2, 0])
    pitch = float(np.arcsin(np.clip(sp, -1.0, 1.0)))
    if abs(sp) > 1 - 1e-12:  # gimbal lock: put everything in yaw
        roll = 0.0
        yaw = float(np.arctan2(-rot[0, 1], rot[1, 1]))
    else:
        roll = float(np.arctan2(rot[2, 1], rot[2, 2]))
        yaw = float(np.arctan2(rot[1, 0], rot[0, 0]))
    return _half_open(roll), pitch, _half_open(yaw)


def _half_open(angle: float) -> float:
    """The angle in (-pi, pi]: a half turn reads +pi whatever the sign of a zero or a rounding
    error (arctan2 gives -pi for -0.0), so the same rotation writes the same URDF text."""
    return float(np.pi) if angle <= -np.pi + 1e-9 else angle


def rpy_to_quat(rpy: Sequence[float]) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of URDF roll-pitch-yaw angles."""
    from scipy.spatial.transform import Rotation

    return tuple(float(v) for v in Rotation.from_euler("xyz", rpy).as_quat())


def matrix_to_quat(matrices: np.ndarray) -> np.ndarray:
    """Quaternions (x, y, z, w) of rotation (or 4x4) matrices, shape (..., 4)."""
    from scipy.spatial.transform import Rotation

    m = np.asarray(matrices, dtype=float)
    return Rotation.from_matrix(m[..., :3, :3]).as_quat()


def transform(xyz: Sequence[float], rpy: Sequence[float]) -> np.ndarray:
    """4x4 homogeneous transform from a translation and URDF rpy."""
    out = np.eye(4)
    out[:3, :3] = rpy_to_matrix(rpy)
    out[:3, 3] = np.asarray(xyz, dtype=float)
    return out


def cross_matrix(axis: Sequence[float]) -> np.ndarray:
    """The cross-product matrix K of an axis (K @ v = axis x v; Rodrigues: R = I + sin K +
    (1 - cos) K @ K for a unit axis)."""
    x, y, z = (float(a) for a in axis)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def segment_pose(start: Sequence[float], end: Sequence[float]) -> tuple[np.ndarray, tuple, float]:
    """Centre, rpy and length of a z-aligned shape spanning the segment start→end."""
    a, b = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    d = b - a
    length = float(np.linalg.norm(d))
    if length < 1e-12:
        return a, (0.0, 0.0, 0.0), 0.0
    z = d / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return (a + b) / 2.0, matrix_to_rpy(np.column_stack([x, y, z])), length
