"""Synergy-actuated hands (seed 000 §IV.C): every independent joint driven by a few motors
along the hand's PMDs, as data in hand.yaml.

A ``synergies`` section (radians, whatever the file's ``units``)::

    synergies:
      units: rad
      source: models/sah/pmd (sha256 …)      # free text: where the directions came from
      motors:
      - {name: synergy.1, range: [-0.50, 1.58], direction: {index.inner: 0.36, ...}}
      - ...
      origin: {thumb.roll: 0.26, ...}         # independent joints at all motors 0

makes the independent joints ``clip(origin + Σ_k s_k · direction_k)`` for motor inputs
``s`` in their ranges. ``HandSpec.expand`` projects any independent values onto this set
(least squares, inputs clipped to their ranges), then applies the joint limits (a joint at
its stop stays there, as in a coupled mechanism), so postures, mappings, planned grasps and
simulation targets all stay on what the motors can reach. (The projection of an already
clipped posture may differ from the motors' inputs that produced it: expand is not meant to
be applied twice.)
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from graspsim.errors import SpecError


@dataclass(frozen=True)
class Synergies:
    """Motors → independent joints: q = origin + s @ matrix, s clipped to [lower, upper]."""

    names: tuple[str, ...]
    origin: np.ndarray  # (J,) over the hand's independent joints
    matrix: np.ndarray  # (k, J): row k is motor k's direction
    lower: np.ndarray  # (k,) motor input range
    upper: np.ndarray
    source: str = ""
    _pinv: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_pinv", np.linalg.pinv(self.matrix))

    def inputs(self, independent: np.ndarray) -> np.ndarray:
        """Motor inputs (..., k) whose posture is nearest (least squares) to ``independent``."""
        s = (np.asarray(independent, dtype=float) - self.origin) @ self._pinv
        return np.clip(s, self.lower, self.upper)

    def independent(self, inputs: np.ndarray) -> np.ndarray:
        """Independent joint values (..., J) for motor inputs (..., k)."""
        return self.origin + np.asarray(inputs, dtype=float) @ self.matrix

    def project(self, independent: np.ndarray) -> np.ndarray:
        """The reachable posture nearest to ``independent`` (inputs clipped to their ranges)."""
        return self.independent(self.inputs(independent))

    def to_dict(self, joint_names: tuple[str, ...]) -> dict:
        """The ``synergies`` section of hand.yaml."""
        motors = [{"name": n, "range": [round(float(lo), 6), round(float(hi), 6)],
                   "direction": {j: round(float(w), 6)
                                 for j, w in zip(joint_names, row, strict=True)}}
                  for n, lo, hi, row in zip(self.names, self.lower, self.upper, self.matrix,
                                            strict=True)]
        return {"units": "rad", "source": self.source, "motors": motors,
                "origin": {j: round(float(v), 6)
                           for j, v in zip(joint_names, self.origin, strict=True)}}


def _num(value, source, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SpecError(source, where, f"expected a finite number, got {value!r}")
    return float(value)


def _over_joints(data, source, where: str, independent: tuple[str, ...],
                 complete: bool) -> np.ndarray:
    if not isinstance(data, Mapping):
        raise SpecError(source, where, "expected a mapping joint -> value")
    out = np.zeros(len(independent))
    for key, value in data.items():
        if key not in independent:
            raise SpecError(source, f"{where}.{key}", f"not an independent joint (known: "
                            f"{', '.join(independent)})")
        out[independent.index(key)] = _num(value, source, f"{where}.{key}")
    missing = [j for j in independent if j not in data]
    if complete and missing:
        raise SpecError(source, where, f"no value for {', '.join(missing)}")
    return out


def parse_synergies(source, data, independent: tuple[str, ...]) -> Synergies | None:
    """Validate a hand.yaml ``synergies`` section (None when absent)."""
    if data is None:
        return None
    if not isinstance(data, Mapping):
        raise SpecError(source, "synergies", "expected a mapping with motors and origin")
    if data.get("units", "rad") != "rad":
        raise SpecError(source, "synergies.units", f"expected rad, got {data.get('units')!r}")
    motors = data.get("motors")
    if not isinstance(motors, list) or not motors:
        raise SpecError(source, "synergies.motors", "expected a non-empty list of motors")
    if len(motors) > len(independent):
        raise SpecError(source, "synergies.motors", f"{len(motors)} motors for "
                        f"{len(independent)} independent joints")
    names, rows, lower, upper = [], [], [], []
    for i, m in enumerate(motors):
        where = f"synergies.motors[{i}]"
        if not isinstance(m, Mapping):
            raise SpecError(source, where, "expected {name, range, direction}")
        name = m.get("name")
        if not isinstance(name, str) or not name or name in names:
            raise SpecError(source, f"{where}.name", f"expected a distinct name, got {name!r}")
        rng = m.get("range")
        if not isinstance(rng, list) or len(rng) != 2:
            raise SpecError(source, f"{where}.range", "expected [low, high]")
        lo, hi = (_num(v, source, f"{where}.range") for v in rng)
        if not lo < hi:
            raise SpecError(source, f"{where}.range", f"expected low < high, got {rng}")
        row = _over_joints(m.get("direction"), source, f"{where}.direction", independent,
                           complete=False)
        if np.linalg.norm(row) < 1e-9:
            raise SpecError(source, f"{where}.direction", "must move at least one joint")
        names.append(name)
        rows.append(row)
        lower.append(lo)
        upper.append(hi)
    matrix = np.array(rows)
    if np.linalg.matrix_rank(matrix) < len(rows):
        raise SpecError(source, "synergies.motors", "motor directions are linearly dependent")
    origin = _over_joints(data.get("origin"), source, "synergies.origin", independent,
                          complete=True)
    return Synergies(tuple(names), origin, matrix, np.array(lower), np.array(upper),
                     str(data.get("source", "")))
