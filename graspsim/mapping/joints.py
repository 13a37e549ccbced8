"""Direct joint mapping, human joint angles → robot joints, read from a hand's ``mapping`` section.

Each independent robot joint is ``gain · Σ wᵢ · humanᵢ + offset`` (or a fixed value), clipped
to the joint's limits; coupled joints then follow their leaders. The whole map is one matrix
product, so a frame costs a few microseconds. Example ``hand.yaml`` section::

    mapping:
      source: cyberglove22          # human joint names (graspsim.types)
      units: deg                    # for offsets and fixed values (default rad)
      fingers: {index: index}       # robot finger → human finger, for fingertip agreement
      joints:
        index.inner: {from: index.mcp}
        index.abduction: {from: {middle_index.abduction: -1.0}, gain: 1.0, offset: 0}
        middle.abduction: {fixed: 0}
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from graspsim.errors import SpecError
from graspsim.hands.spec import HandSpec
from graspsim.model.fields import FieldReader
from graspsim.types import CYBERGLOVE22_CHANNELS, JointTargets

_ENTRY_KEYS = {"from", "gain", "offset", "fixed"}


@dataclass(frozen=True)
class JointMapping:
    """A compiled direct joint mapping for one hand: independent = clip(W·human + b)."""

    hand: HandSpec
    source_names: tuple[str, ...]
    matrix: np.ndarray  # (independent joints, source names)
    offset: np.ndarray  # (independent joints,)
    fingers: dict[str, str]

    @property
    def target_names(self) -> tuple[str, ...]:
        """The robot's independent joints, in the order of the matrix rows."""
        return self.hand.independent_joints

    def independent(self, human: np.ndarray) -> np.ndarray:
        """Independent robot joint values for human angles of shape (..., len(source_names))."""
        values = np.asarray(human, dtype=float) @ self.matrix.T + self.offset
        lo, hi = self._independent_limits()
        return np.clip(values, lo, hi)

    def full(self, human: np.ndarray) -> np.ndarray:
        """Every robot joint (couplings applied, clipped) over ``hand.joint_names``."""
        return self.hand.expand(self.independent(human))

    def targets(self, human: np.ndarray) -> JointTargets:
        """Named joint targets for one frame of human angles."""
        return JointTargets(self.hand.name, self.hand.joint_names, self.full(human))

    def _independent_limits(self) -> tuple[np.ndarray, np.ndarray]:
        cached = getattr(self, "_limits", None)
        if cached is None:
            idx = [self.hand.joint_names.index(n) for n in self.hand.independent_joints]
            cached = (self.hand.lower[idx], self.hand.upper[idx])
            object.__setattr__(self, "_limits", cached)
        return cached

    def with_parameters(self, matrix: np.ndarray, offset: np.ndarray) -> JointMapping:
        """The same mapping with other gains (matrix) and offsets."""
        return JointMapping(self.hand, self.source_names, np.array(matrix), np.array(offset),
                            dict(self.fingers))

    def to_dict(self, units: str = "deg") -> dict:
        """The mapping as a ``hand.yaml`` section (round-trips through ``compile_mapping``)."""
        scale = 180.0 / math.pi if units == "deg" else 1.0
        joints: dict[str, dict] = {}
        for row, name in enumerate(self.target_names):
            weights = {
                src: round(float(w), 6)
                for src, w in zip(self.source_names, self.matrix[row], strict=True)
                if w != 0.0
            }
            off = round(float(self.offset[row]) * scale, 6)
            if not weights:
                joints[name] = {"fixed": off}
            else:
                joints[name] = {"from": weights, "gain": 1.0, "offset": off}
        return {"source": "cyberglove22", "units": units, "fingers": dict(self.fingers),
                "joints": joints}


def compile_mapping(hand: HandSpec, section: Mapping | None = None) -> JointMapping:
    """Validate and compile a mapping section (default: the hand's own) into a JointMapping."""
    data = hand.mapping if section is None else section
    src = f"{hand.source}"
    if not data:
        raise SpecError(src, "mapping", "this hand has no glove mapping section")
    if not isinstance(data, Mapping):
        raise SpecError(src, "mapping", "expected a mapping")
    source = data.get("source", "cyberglove22")
    if source != "cyberglove22":
        raise SpecError(src, "mapping.source", f"unsupported source {source!r} (cyberglove22)")
    units = data.get("units", "rad")
    if units not in ("rad", "deg"):
        raise SpecError(src, "mapping.units", f"expected rad or deg, got {units!r}")
    r = FieldReader(src, math.pi / 180.0 if units == "deg" else 1.0)
    names = CYBERGLOVE22_CHANNELS
    col = {n: i for i, n in enumerate(names)}
    rows = {n: i for i, n in enumerate(hand.independent_joints)}
    matrix = np.zeros((len(rows), len(names)))
    offset = np.zeros(len(rows))
    entries = data.get("joints")
    if not isinstance(entries, Mapping):
        raise SpecError(src, "mapping.joints", "expected a mapping of robot joint → entry")
    for joint, entry in entries.items():
        where = f"mapping.joints.{joint}"
        if joint in hand.couplings:
            raise SpecError(src, where, f"is coupled to {hand.couplings[joint].follows}; map that")
        if joint not in rows:
            raise SpecError(src, where, f"not an independent joint of {hand.name} "
                                        f"(known: {', '.join(hand.independent_joints)})")
        if not isinstance(entry, Mapping) or not set(entry) <= _ENTRY_KEYS:
            raise SpecError(src, where, f"expected keys among {sorted(_ENTRY_KEYS)}")
        if "fixed" in entry:
            if "from" in entry:
                raise SpecError(src, where, "give either 'fixed' or 'from', not both")
            offset[rows[joint]] = r.angle(entry["fixed"], f"{where}.fixed")
            continue
        if "from" not in entry:
            raise SpecError(src, where, "missing 'from' (a human joint or {joint: weight})")
        sources = entry["from"]
        weights = {sources: 1.0} if isinstance(sources, str) else sources
        if not isinstance(weights, Mapping) or not weights:
            raise SpecError(src, f"{where}.from", "expected a joint name or {joint: weight}")
        gain = r.number(entry.get("gain", 1.0), f"{where}.gain")
        for human, weight in weights.items():
            if human not in col:
                raise SpecError(src, f"{where}.from", f"unknown human joint {human!r}")
            matrix[rows[joint], col[human]] += gain * r.number(weight, f"{where}.from.{human}")
        offset[rows[joint]] = r.angle(entry.get("offset", 0.0), f"{where}.offset")
    missing = [n for n in hand.independent_joints if n not in entries]
    if missing:
        raise SpecError(src, "mapping.joints", f"no entry for {', '.join(missing)}")
    fingers = dict(data.get("fingers", {}) or {})
    known_fingers = {f.name for f in hand.fingers}
    for robot_finger in fingers:
        if robot_finger not in known_fingers:
            raise SpecError(src, "mapping.fingers", f"unknown finger {robot_finger!r}")
    return JointMapping(hand, names, matrix, offset, fingers)

