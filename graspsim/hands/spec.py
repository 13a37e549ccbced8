"""The hand specification: dataclasses and the validated ``HandSpec`` built from hand.yaml."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from graspsim.errors import UnknownNameError
from graspsim.hands.synergy import Synergies
from graspsim.model.geometry import Geometry

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class JointSpec:
    """A joint between two links; ``type`` is ``revolute`` (movable) or ``fixed``."""

    name: str
    parent: str
    child: str
    origin_xyz: Vec3
    origin_rpy: Vec3
    axis: Vec3
    lower: float
    upper: float
    effort: float
    velocity: float
    type: str = "revolute"


@dataclass(frozen=True)
class Coupling:
    """A follower joint driven by another: q = ratio * q[follows] + offset."""

    follows: str
    ratio: float
    offset: float = 0.0


@dataclass(frozen=True)
class FingerSpec:
    """A finger: its joints (base to tip), the tip link and the tip point in that link's frame."""

    name: str
    joints: tuple[str, ...]
    tip_link: str
    tip_point: Vec3


#: Fields an optional per-grasp ``approach:`` entry of hand.yaml may set (the trial planner's
#: approach rule, graspsim.sim.planner.ApproachRule): name -> allowed strings, or the type.
APPROACH_FIELDS: dict[str, tuple[str, ...] | type] = {
    "side": ("top", "side", "auto"),
    "orient": ("spread_long", "spread_thin", "fingers_down", "squeeze_thin", "palm_up"),
    "reach": ("palm", "tips"),
    "target": ("com", "top"),
    "move": ("approach", "down", "fingers"),
    "clearance": float,  # m
    "along_fingers": float,
    "top_depth": float,  # m
    "standoff": float,  # m
    "offset": tuple,  # (x, y, z) m: where the target point sits in the palm frame
    "flip": bool,  # turn the hand 180 deg about the approach direction
    "tilt": float,  # radians (degrees in a deg file): pitch the hand about its spread line
}


@dataclass(frozen=True)
class GraspPosture:
    """Pre-shape and closed posture of one grasp type, over independent joints (radians).

    ``approach`` holds optional per-hand overrides of the planner's approach rule for this
    grasp type (keys of APPROACH_FIELDS; lengths in m, ``tilt`` in radians); empty by default.
    """

    preshape: dict[str, float]
    closed: dict[str, float]
    approach: dict[str, object] = field(default_factory=dict)


@dataclass(frozen=True)
class LinkSpec:
    """A link's shapes and mass properties (CoM and inertia about the CoM, link axes)."""

    name: str
    collisions: tuple[Geometry, ...]
    visuals: tuple[Geometry, ...]
    mass: float
    com: Vec3
    inertia: np.ndarray = field(compare=False)
    color: tuple[float, float, float, float] = (0.7, 0.7, 0.7, 1.0)


@dataclass
class HandSpec:
    """A validated hand: kinematic tree, couplings, fingers, frames, postures, URDF location."""

    name: str
    source: Path
    urdf_path: Path
    palm_link: str
    all_joints: tuple[JointSpec, ...]  # every joint (fixed ones too) in URDF order
    couplings: dict[str, Coupling]
    fingers: tuple[FingerSpec, ...]
    palm_frame: tuple[Vec3, Vec3]
    approach_axis: Vec3
    poses: dict[str, dict[str, float]]
    grasps: dict[str, GraspPosture]
    mapping: dict
    links: dict[str, LinkSpec] | None = None  # None when the URDF is external
    human_length: float | None = None
    human_params: dict | None = None
    description: str = ""
    generated: bool = True  # the URDF is written from this spec (False: external URDF)
    #: motors along PMDs driving every independent joint (graspsim.hands.synergy), or None
    synergies: Synergies | None = None

    def __post_init__(self) -> None:
        self.joints: tuple[JointSpec, ...] = tuple(j for j in self.all_joints if j.type != "fixed")
        self.joint_names: tuple[str, ...] = tuple(j.name for j in self.joints)
        self.independent_joints: tuple[str, ...] = tuple(
            n for n in self.joint_names if n not in self.couplings
        )
        self.lower = np.array([j.lower for j in self.joints])
        self.upper = np.array([j.upper for j in self.joints])
        self._index = {n: i for i, n in enumerate(self.joint_names)}
        self._ind_index = np.array([self._index[n] for n in self.independent_joints], dtype=int)
        self._followers = [
            (self._index[f], self._index[c.follows], c.ratio, c.offset)
            for f, c in self.couplings.items()
        ]

    @property
    def link_names(self) -> tuple[str, ...]:
        """The palm link followed by every child link in URDF order."""
        return (self.palm_link, *(j.child for j in self.all_joints))

    def finger_chains(self) -> dict[str, tuple[str, tuple[str, ...]]]:
        """Link name -> (finger name, the finger's movable joints from its base to that link).

        Every link of a finger is named: each movable joint's child, the links fixed to one,
        and the tip link; the palm and links outside the fingers are absent. The one place
        the finger topology is read from the kinematic tree.
        """
        if getattr(self, "_finger_chains", None) is None:
            fixed: dict[str, list[str]] = {}
            for j in self.all_joints:
                if j.type == "fixed":
                    fixed.setdefault(j.parent, []).append(j.child)
            out: dict[str, tuple[str, tuple[str, ...]]] = {}
            for finger in self.fingers:
                chain: list[str] = []
                for name in finger.joints:
                    chain.append(name)
                    stack = [self.joint(name).child]
                    while stack:
                        link = stack.pop()
                        out[link] = (finger.name, tuple(chain))
                        stack.extend(fixed.get(link, ()))
                out.setdefault(finger.tip_link, (finger.name, tuple(chain)))
            self._finger_chains = out
        return dict(self._finger_chains)

    def joint(self, name: str) -> JointSpec:
        """The movable joint called ``name``."""
        if name not in self._index:
            raise UnknownNameError("joint", name, self.joint_names)
        return self.joints[self._index[name]]

    def expand(self, independent: Mapping[str, float] | np.ndarray) -> np.ndarray:
        """Full joint vector over joint_names from independent values (couplings applied, clipped).

        A mapping may omit joints (they take 0 clipped into limits); an array has shape
        (..., len(independent_joints)). A synergy hand first projects the values onto what its
        motors reach (``synergies.project``).
        """
        if isinstance(independent, Mapping):
            values = np.zeros(len(self.independent_joints))
            pos = {n: i for i, n in enumerate(self.independent_joints)}
            for name, value in independent.items():
                if name not in pos:
                    raise UnknownNameError("independent joint", name, self.independent_joints)
                values[pos[name]] = float(value)
        else:
            values = np.asarray(independent, dtype=float)
            if values.shape[-1:] != (len(self.independent_joints),):
                raise ValueError(
                    f"expected (..., {len(self.independent_joints)}) independent values, "
                    f"got shape {values.shape}"
                )
        if self.synergies is not None:
            values = self.synergies.project(values)
        full = np.zeros((*values.shape[:-1], len(self.joint_names)))
        full[..., self._ind_index] = values
        for follower, leader, ratio, offset in self._followers:
            full[..., follower] = ratio * full[..., leader] + offset
        return np.clip(full, self.lower, self.upper)

    def posture(self, name: str) -> np.ndarray:
        """Full joint vector of a named pose (``zero``, ``open``, ``closed`` …)."""
        if name not in self.poses:
            raise UnknownNameError("pose", name, list(self.poses))
        return self.expand(self.poses[name])

    def summary(self) -> dict:
        """Name, independent DOF, total joints and finger names (for ``hands list``)."""
        return {
            "name": self.name,
            "dof": len(self.synergies.names if self.synergies else self.independent_joints),
            "joints": len(self.joint_names),
            "fingers": [f.name for f in self.fingers],
        }
