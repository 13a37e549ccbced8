"""What seed 000 §III reads off a PMD basis: finger lines and their angles (Tables III–IV),
joint contributions (Fig. 7), the "0" configuration, the workspace box (Fig. 9) and the
joint-space error of projecting held-out postures into the m-PMD space.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspsim.errors import SpecError
from graspsim.mapping.joints import JointMapping
from graspsim.pmd.basis import PmdBasis, line_angle_deg
from graspsim.pmd.protocol import JOINT_GROUPS

#: Seed 000's published figures (§III, Tables II–IV).
SEED = {
    "explained_3": 0.7054,
    "zero_point": (0.1142, 0.6373, 0.3200),
    "lines": {"thumb": (0.4797, -0.5800, -0.3216), "index": (-0.2351, -0.0270, -0.3195),
              "middle": (-0.6871, -0.1497, -0.8064), "ring": (-0.8336, -1.1917, 0.8619)},
    "angles": {("thumb", "index"): 89.0090, ("thumb", "middle"): 88.9163,
               ("thumb", "ring"): 89.4153, ("index", "middle"): 5.8069,
               ("index", "ring"): 85.9714, ("middle", "ring"): 88.2218},
    "origin": (-0.7, 0.17, -0.2, -0.12, -0.06, -0.2, -0.16, 0, -0.24, -0.2, 0.34, -0.4, -0.2),
}
SINGLE_FINGER_GROUPS = {g.single_finger: g.id for g in JOINT_GROUPS if g.single_finger}


@dataclass(frozen=True)
class FingerLine:
    """The line a single-finger group's samples follow in the m-PMD space."""

    finger: str
    group: int
    direction: np.ndarray  # unit vector, sign: largest-magnitude entry positive
    centre: np.ndarray
    length: float  # 5-95 % extent of the samples along the direction
    straightness: float  # share of the group's m-PMD variance along the line


def _require_samples(basis: PmdBasis) -> tuple[np.ndarray, np.ndarray]:
    if basis.samples is None or basis.sample_groups is None:
        raise SpecError(basis.hand, "samples", "this basis stores no fitted samples")
    return basis.samples.astype(float), basis.sample_groups


def finger_lines(basis: PmdBasis, m: int = 3) -> dict[str, FingerLine]:
    """Lines of the single-finger groups (Table I ids 3–6) in the m-PMD space (Table III)."""
    h, groups = _require_samples(basis)
    out = {}
    for finger, gid in SINGLE_FINGER_GROUPS.items():
        q = basis.project(h[groups == gid], m)
        if len(q) < 2:
            continue
        centre = q.mean(axis=0)
        _, s, vt = np.linalg.svd(q - centre, full_matrices=False)
        u = vt[0] * np.sign(vt[0][np.argmax(np.abs(vt[0]))])
        t = (q - centre) @ u
        length = float(np.percentile(t, 95) - np.percentile(t, 5))
        share = float(s[0] ** 2 / np.sum(s**2)) if np.sum(s**2) > 0 else 0.0
        out[finger] = FingerLine(finger, gid, u, centre, length, share)
    return out


def line_angles(lines: dict[str, FingerLine]) -> dict[tuple[str, str], float]:
    """Angles (deg, 0–90) between every pair of finger lines (Table IV)."""
    return {(a, b): line_angle_deg(lines[a].direction, lines[b].direction)
            for a, b in itertools.combinations(lines, 2)}


def joint_segments(basis: PmdBasis, m: int = 3) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Each joint's range (its limits) as a segment in the m-PMD space (Fig. 7)."""
    e = basis.components[:m]
    out = {}
    for j, name in enumerate(basis.joint_names):
        lo = basis.lower[j] if len(basis.lower) else basis.samples[:, j].min()
        hi = basis.upper[j] if len(basis.upper) else basis.samples[:, j].max()
        out[name] = (e[:, j] * (lo - basis.origin[j]), e[:, j] * (hi - basis.origin[j]))
    return out


def zero_point(basis: PmdBasis, mapping: JointMapping, m: int = 3) -> np.ndarray:
    """Where the hand's "0" configuration (all joints 0, clipped into limits) lies (§III.B)."""
    hand = mapping.hand
    full = hand.expand({})
    h = np.array([full[hand.joint_names.index(n)] for n in basis.joint_names])
    return basis.project(h, m)


def heldout_postures(files: list[Path], mapping: JointMapping) -> tuple[np.ndarray, np.ndarray]:
    """Robot joints (clipped, as the direct mapping drives the hand) of held-out recordings,
    and which frames are in the ``hold`` phase."""
    from graspsim.pmd.fit import load_samples

    parts, holds = [], []
    from graspsim.glove.recording_io import read_recording

    for f in files:
        samples = load_samples([f], mapping.source_names)
        parts.append(mapping.independent(samples.human))
        phases = read_recording(f).phases
        holds.append(np.array([p == "hold" for p in phases]) if phases else
                     np.zeros(len(samples.human), dtype=bool))
    return np.vstack(parts), np.concatenate(holds)


def reconstruction_errors(basis: PmdBasis, h: np.ndarray) -> np.ndarray:
    """RMS joint-space error (rad) of projecting h into the m-PMD space, for m = 1..J."""
    if h.shape[1] != basis.dim:
        raise SpecError(basis.hand, "joint_names", f"postures have {h.shape[1]} joints, the "
                        f"basis {basis.dim}")
    return np.array([float(np.sqrt(np.mean((basis.reconstruct(basis.project(h, m)) - h) ** 2)))
                     for m in range(1, basis.dim + 1)])


def closed_posture_errors(basis: PmdBasis, mapping: JointMapping, m: int = 3,
                          box: bool = False) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Each grasp type's closed posture and its m-PMD projection (independent joints, rad)."""
    hand = mapping.hand
    proj = basis.projector(m, clip_to_box=box, clip_to_limits=True)
    out = {}
    for gtype, posture in hand.grasps.items():
        full = hand.expand(posture.closed)
        h = np.array([full[hand.joint_names.index(n)] for n in basis.joint_names])
        out[gtype] = (h, proj(h))
    return out


def finger_capture(basis: PmdBasis, m: int = 3) -> dict[str, float]:
    """Share of each finger's flexion direction (its joints together) inside the m-PMD space.

    Near 1 for two fingers means their lines keep the angle of their joint-space directions
    (90° for disjoint joints); parallel lines need a space that holds only their sum.
    """
    e = basis.components[:m]
    out = {}
    for finger in ("thumb", "index", "middle", "ring", "little"):
        idx = [k for k, n in enumerate(basis.joint_names) if n.startswith(finger + ".")
               and "abduction" not in n and not n.endswith(".roll")]
        if not idx:
            continue
        v = np.zeros(basis.dim)
        v[idx] = 1.0 / np.sqrt(len(idx))
        out[finger] = float(np.sum((e @ v) ** 2))
    return out


def pmd_loadings(basis: PmdBasis, k: int, threshold: float = 0.2) -> str:
    """The joints PMD k (1-based) moves, as ``joint ±weight`` for |weight| ≥ threshold."""
    row = basis.components[k - 1]
    order = np.argsort(-np.abs(row))
    return ", ".join(f"{basis.joint_names[j]} {row[j]:+.2f}" for j in order
                     if abs(row[j]) >= threshold)
