"""Shared vocabulary and the small frozen dataclasses that stages pass to each other.

Arrays always travel with their names (``channels``, ``joint_names``); never rely on bare
positional meaning across module boundaries. SI units and radians inside.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: The five grasp types of seed 002, in a fixed order used for tables and class indices.
GRASP_TYPES: tuple[str, ...] = ("hook", "power", "cylindrical", "lateral_pinch", "chuck")

#: Label used when a classifier is not confident enough.
UNKNOWN = "unknown"

#: Class names that mean "the hand is not grasping" (a still hand, an idle class): a
#: classifier may learn them like any class, and the pipeline treats them as no grasp.
NON_GRASP_CLASSES: tuple[str, ...] = ("rest", "none", "no_grasp", "nograsp", "idle", "still")


def is_non_grasp(label: str) -> bool:
    """True when a predicted class name means "no grasp" (see :data:`NON_GRASP_CLASSES`)."""
    return str(label).strip().lower() in NON_GRASP_CLASSES

#: CyberGlove-22 sensors in byte order (facts.md section 1). The human hand model uses the
#: same strings as its joint names, so glove channels map one-to-one onto human joints.
CYBERGLOVE22_CHANNELS: tuple[str, ...] = (
    "thumb.rotation",
    "thumb.mcp",
    "thumb.ip",
    "thumb_index.abduction",
    "index.mcp",
    "index.pip",
    "index.dip",
    "middle.mcp",
    "middle.pip",
    "middle.dip",
    "middle_index.abduction",
    "ring.mcp",
    "ring.pip",
    "ring.dip",
    "ring_middle.abduction",
    "little.mcp",
    "little.pip",
    "little.dip",
    "little_ring.abduction",
    "palm.arch",
    "wrist.flexion",
    "wrist.abduction",
)

#: The 18-sensor glove drops the four DIP sensors and keeps the rest in order.
CYBERGLOVE18_CHANNELS: tuple[str, ...] = tuple(
    c for c in CYBERGLOVE22_CHANNELS if not c.endswith(".dip")
)

#: The 15 finger sensors of the CyberGlove-18: seed 002's 15-D feature vector.
FINGER15_CHANNELS: tuple[str, ...] = tuple(
    c for c in CYBERGLOVE18_CHANNELS if not c.startswith(("palm.", "wrist."))
)

#: The stretch-sensing glove's nine strain sensors in frame order (seed 001, Fig. 1c; see
#: docs/stretch-glove.md). Names say where the trace lies: t/i/m = thumb/index/middle.
STRETCH9_CHANNELS: tuple[str, ...] = (
    "stretch.t_ip", "stretch.t_mcp", "stretch.t_cmc_flex", "stretch.t_cmc_abd",
    "stretch.i_pip", "stretch.i_mcp", "stretch.m_pip", "stretch.m_mcp", "stretch.im_abd",
)

#: The ten joint angles the stretch glove estimates (seed 001's 10-DoF FK model).
STRETCH_JOINTS: tuple[str, ...] = (
    "thumb.cmc_flex", "thumb.cmc_abd", "thumb.mcp", "thumb.ip",
    "index.mcp_flex", "index.mcp_abd", "index.pip",
    "middle.mcp_flex", "middle.mcp_abd", "middle.pip",
)

#: Phases of a grasp trial in a glove recording (per-frame ``phase`` column).
GRASP_PHASES: tuple[str, ...] = ("rest", "reach", "close", "hold", "release")


@dataclass(frozen=True)
class GloveFrame:
    """One glove sample: time (s), sequence number, values in layout order, status byte."""

    time: float
    seq: int
    values: np.ndarray
    channels: tuple[str, ...]
    units: str = "raw"
    status: int | None = None


@dataclass(frozen=True)
class Recording:
    """A glove recording held in memory: ``values`` is (frames, channels).

    Text recordings are decoded into float32 ``values`` (half the memory of float64; raw
    counts are exact) and float64 ``times``; arrays built in code may be float64.

    ``labels`` and ``phases`` are optional per-frame strings; ``meta`` carries free-form
    information such as subject, trial and object names.
    """

    times: np.ndarray
    values: np.ndarray
    channels: tuple[str, ...]
    units: str = "raw"
    layout: str = "custom"
    rate_hz: float | None = None
    labels: tuple[str, ...] | None = None
    phases: tuple[str, ...] | None = None
    meta: dict = field(default_factory=dict)
    source: str = "<memory>"

    def __len__(self) -> int:
        return int(self.values.shape[0])

    def channel(self, name: str) -> np.ndarray:
        """Values of one channel over time."""
        return self.values[:, self.channels.index(name)]


@dataclass(frozen=True)
class GraspPrediction:
    """A recognised grasp type with the class probabilities it came from."""

    label: str
    probabilities: dict[str, float]
    time: float | None = None


@dataclass(frozen=True)
class JointTargets:
    """Named joint position targets (radians) for one hand."""

    hand: str
    names: tuple[str, ...]
    positions: np.ndarray
