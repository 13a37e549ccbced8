"""Seed 000's acquisition protocol as data: the 17 joint groups (Table I), group sizes (Eq. 1)
and the thinning rule that keeps nearly identical consecutive frames from counting twice.

Joint names are the SAH's (Table II); ``GLOVE_CHANNELS`` says which CyberGlove-22 sensors a
person moves for each of them, so a guided session can tell what to move and a synthetic
subject knows what to drive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from graspsim.errors import GraspSimError, UnknownNameError

#: The SAH's 13 joints in seed 000 Table II order (thumb roll first).
TABLE_II_JOINTS: tuple[str, ...] = (
    "thumb.roll", "thumb.abduction", "thumb.inner", "thumb.outer",
    "index.abduction", "index.inner", "index.outer",
    "middle.abduction", "middle.inner", "middle.outer",
    "ring.abduction", "ring.inner", "ring.outer",
)
FINGER_JOINTS: dict[str, tuple[str, ...]] = {
    f: tuple(j for j in TABLE_II_JOINTS if j.startswith(f + "."))
    for f in ("thumb", "index", "middle", "ring")
}

#: Glove sensors a person moves to move each Table II joint (facts.md section 1). Middle
#: abduction has none: the glove measures abduction relative to the middle finger.
GLOVE_CHANNELS: dict[str, tuple[str, ...]] = {
    "thumb.roll": ("thumb.rotation",),
    "thumb.abduction": ("thumb_index.abduction",),
    "thumb.inner": ("thumb.mcp",),
    "thumb.outer": ("thumb.ip",),
    "index.abduction": ("middle_index.abduction",),
    "index.inner": ("index.mcp",),
    "index.outer": ("index.pip", "index.dip"),
    "middle.abduction": (),
    "middle.inner": ("middle.mcp",),
    "middle.outer": ("middle.pip", "middle.dip"),
    "ring.abduction": ("ring_middle.abduction",),
    "ring.inner": ("ring.mcp",),
    "ring.outer": ("ring.pip", "ring.dip"),
}

#: Seed 000's Eq. (1) parameters.
SEED_ALPHA = 0.8
SEED_N = 3**13
#: Default thinning threshold: a frame counts when some joint moved this far (deg) since the
#: last frame that counted (max-norm over the glove's calibrated angles).
THIN_DEG = 3.0
#: The same rule on uncalibrated values, in raw counts (about 3 deg at 0.6 deg/count).
THIN_COUNTS = 5.0


@dataclass(frozen=True)
class JointGroup:
    """One row of Table I: the joints a person moves while the rest of the hand stays still."""

    id: int
    label: str
    joints: tuple[str, ...]  # Table II names

    @property
    def n_joints(self) -> int:
        """n_i of Eq. (1): how many hand joints this group uses."""
        return len(self.joints)

    @property
    def fingers(self) -> tuple[str, ...]:
        """The fingers whose joints move in this group."""
        return tuple(f for f in FINGER_JOINTS if any(j.startswith(f + ".") for j in self.joints))

    @property
    def glove_channels(self) -> tuple[str, ...]:
        """The CyberGlove-22 sensors that move in this group."""
        return tuple(c for j in self.joints for c in GLOVE_CHANNELS[j])

    @property
    def single_finger(self) -> str | None:
        """The finger, when this group moves all the joints of exactly one finger."""
        f = self.fingers
        return f[0] if len(f) == 1 and set(self.joints) == set(FINGER_JOINTS[f[0]]) else None

    @property
    def instruction(self) -> str:
        """What the person is asked to do."""
        return f"move only: {self.label}"


def _group(gid: int, *parts: str) -> JointGroup:
    joints: list[str] = []
    for p in parts:
        joints += FINGER_JOINTS[p] if p in FINGER_JOINTS else [p]
    label = " + ".join(p.replace(".", " ") for p in parts)
    return JointGroup(gid, label, tuple(j for j in TABLE_II_JOINTS if j in joints))


#: Table I of seed 000.
JOINT_GROUPS: tuple[JointGroup, ...] = (
    _group(1, "thumb.abduction", "thumb.inner", "thumb.outer"),
    _group(2, "thumb.roll", "thumb.abduction", "thumb.inner"),
    _group(3, "thumb"),
    _group(4, "index"),
    _group(5, "middle"),
    _group(6, "ring"),
    _group(7, "thumb", "index"),
    _group(8, "thumb", "middle"),
    _group(9, "thumb", "ring"),
    _group(10, "index", "middle"),
    _group(11, "middle", "ring"),
    _group(12, "index", "ring"),
    _group(13, "thumb", "index", "middle"),
    _group(14, "thumb", "index", "ring"),
    _group(15, "thumb", "middle", "ring"),
    _group(16, "index", "middle", "ring"),
    _group(17, "thumb", "index", "middle", "ring"),
)


def group(gid: int) -> JointGroup:
    """The Table I group with this id (1..17)."""
    for g in JOINT_GROUPS:
        if g.id == gid:
            return g
    raise UnknownNameError("joint group", str(gid), [str(g.id) for g in JOINT_GROUPS])


@dataclass(frozen=True)
class ProtocolParams:
    """Eq. (1) parameters and the thinning threshold of one session."""

    alpha: float = SEED_ALPHA
    n: float = SEED_N
    scale: float = 1.0
    thin_deg: float = THIN_DEG

    def __post_init__(self) -> None:
        for name in ("alpha", "n", "scale", "thin_deg"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise GraspSimError(f"pmd protocol: {name} must be a finite number >= 0, "
                                    f"got {value!r}")
        if self.scale * self.n <= 0:
            raise GraspSimError("pmd protocol: scale * N must be > 0")

    def to_dict(self) -> dict:
        """Plain-JSON form (stored in recordings and basis manifests)."""
        return {"alpha": self.alpha, "N": self.n, "scale": self.scale, "thin_deg": self.thin_deg}


#: The shipped session's parameters: the seed's Eq. (1) scaled by 1.5e-4 (183..225 samples a
#: group, 3,484 a subject; recordings/README.md says why), thinned at 3 deg.
SESSION_PARAMS = ProtocolParams(scale=1.5e-4)


def group_size(n_joints: int, alpha: float = SEED_ALPHA, n: float = SEED_N) -> float:
    """Eq. (1): d_i = N·exp(−α / n_i), unrounded."""
    if n_joints < 1:
        raise GraspSimError(f"pmd protocol: a group uses at least one joint, got {n_joints}")
    return n * math.exp(-alpha / n_joints)


def group_sizes(params: ProtocolParams | None = None) -> dict[int, int]:
    """Samples wanted per group id: round(scale · d_i), at least 1 (default: the seed's)."""
    params = params if params is not None else ProtocolParams()
    return {g.id: max(1, round(params.scale * group_size(g.n_joints, params.alpha, params.n)))
            for g in JOINT_GROUPS}


def thin_mask(values: np.ndarray, threshold: float, last: np.ndarray | None = None) -> np.ndarray:
    """Which frames count: a frame counts when max|frame − last counted frame| ≥ threshold.

    The first frame counts unless ``last`` (the previous counted frame) is given. ``values``
    is (frames, channels) in any units; the threshold is in the same units.
    """
    values = np.asarray(values, dtype=float)
    keep = np.zeros(len(values), dtype=bool)
    ref = None if last is None else np.asarray(last, dtype=float)
    for i, row in enumerate(values):
        if ref is None or np.max(np.abs(row - ref)) >= threshold:
            keep[i] = True
            ref = row
    return keep


class Thinner:
    """Streaming form of :func:`thin_mask`: ``accept(frame)`` says whether the frame counts."""

    def __init__(self, threshold: float):
        self.threshold = float(threshold)
        self.last: np.ndarray | None = None
        self.seen = self.kept = 0

    def accept(self, values: np.ndarray) -> bool:
        """True when the frame counts (and becomes the new reference)."""
        self.seen += 1
        v = np.asarray(values, dtype=float)
        if self.last is not None and np.max(np.abs(v - self.last)) < self.threshold:
            return False
        self.last = v.copy()
        self.kept += 1
        return True
