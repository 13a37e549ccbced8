"""A design's constraints: no self-collision at the open pose, a size and a mass budget."""

from __future__ import annotations

import numpy as np

from graspsim.design.spec import DesignSpec


def hand_span(hand, q: np.ndarray) -> float:
    """The largest distance (m) between two link origins or fingertips of the hand at ``q``."""
    from graspsim.hands.kinematics import HandKinematics

    kin = HandKinematics(hand)
    poses = kin.link_poses(q)
    points = np.vstack([np.stack([p[:3, 3] for p in poses.values()]),
                        kin.fingertip_positions(q)])
    gaps = points[:, None, :] - points[None, :, :]
    return float(np.sqrt((gaps ** 2).sum(-1)).max())


def pose_collisions(hand, pose: str) -> list[tuple[str, str, float]]:
    """Pairs of links that penetrate each other at a named pose (PyBullet)."""
    from graspsim.sim.inspect import LoadedHand

    with LoadedHand(hand) as loaded:
        loaded.set_joints(hand.posture(pose))
        return loaded.self_collisions()


def violations(spec: DesignSpec, hand, mass: float) -> list[str]:
    """Why the design breaks its constraints (empty: it keeps them all)."""
    out = []
    pose = spec.pose
    if pose is not None:
        pairs = pose_collisions(hand, pose)
        if pairs:
            out.append(f"self-collision at pose {pose}: " + ", ".join(
                f"{a}-{b} {-d * 1000:.1f} mm" for a, b, d in pairs))
    if spec.max_span is not None:
        span = hand_span(hand, hand.posture(pose or "zero"))
        if span > spec.max_span:
            out.append(f"span {span:.3f} m > max_span {spec.max_span:.3f} m")
    if spec.max_mass is not None and mass > spec.max_mass:
        out.append(f"mass {mass:.3f} kg > max_mass {spec.max_mass:.3f} kg")
    return out
