"""What a session tells its sinks: frozen event records and the Sink protocol.

A session emits, in order: :class:`SessionStarted` once, then per glove stream a
:class:`StreamStarted`, a :class:`FrameProcessed` per frame and, at each recognised grasp, a
:class:`GraspRecognised` followed by one :class:`TrialDone` per hand; :class:`SessionEnded`
last. A sink (rerun logger, results table, a bridge) sees only these records.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from graspsim.hands.spec import HandSpec
from graspsim.scene.spec import ObjectSpec
from graspsim.sim.results import TrialResult
from graspsim.sim.trace import TrialTrace
from graspsim.types import GloveFrame, GraspPrediction


@dataclass(frozen=True)
class HandInfo:
    """A hand the session drives and where its base link sits in its world."""

    name: str
    spec: HandSpec
    base: np.ndarray  # 4x4 world from the hand's base link while it follows the glove


@dataclass(frozen=True)
class SessionStarted:
    """The session's hands, before any stream."""

    hands: tuple[HandInfo, ...]


@dataclass(frozen=True)
class StreamStarted:
    """A glove stream (a file, a device) starts."""

    source: str
    rate_hz: float


@dataclass(frozen=True)
class FrameProcessed:
    """One glove frame through the pipeline: human posture, each hand's targets, classifier."""

    frame: GloveFrame
    human: np.ndarray  # 22 human joint angles (rad)
    targets: Mapping[str, np.ndarray]  # per hand: joint targets over its joint names
    probabilities: Mapping[str, float] | None  # the classifier's current class probabilities
    phase: str  # the glove segmenter's phase (rest, moving, hold ...)
    #: per hand mapped through a synergy space (``--mapping pmd:M``): (coordinate names, values)
    synergy: Mapping[str, tuple[tuple[str, ...], np.ndarray]] = field(default_factory=dict)


@dataclass(frozen=True)
class GraspRecognised:
    """A grasp found in the stream, before its trials run."""

    index: int
    time: float
    true_label: str | None
    prediction: GraspPrediction
    chosen: str  # the pre-shape taken: the recognised type or "unknown"
    source: str = ""


@dataclass(frozen=True)
class HandOutcome:
    """One robot hand's trial for one recognised grasp (``result`` None when skipped)."""

    hand: str
    grasp_type: str
    object: str | None
    result: TrialResult | None
    skipped: str = ""
    #: the glove's mapped grasp tried unrefined (``--grasp glove``), beside ``result``
    mapped: TrialResult | None = None
    preshape: Mapping[str, float] | None = None  # postures of the plan ``result`` tried
    closed: Mapping[str, float] | None = None
    mapped_closed: Mapping[str, float] | None = None  # the glove's closed posture (mapped)


@dataclass(frozen=True)
class TrialDone:
    """One hand's trial of a recognised grasp, with its sampled trace (if tracing)."""

    grasp: GraspRecognised
    outcome: HandOutcome
    trace: TrialTrace | None = None
    object_spec: ObjectSpec | None = None  # the trial's object (for its mesh)


@dataclass(frozen=True)
class GraspEvent:
    """A grasp found in the stream: when, what it was, what was recognised, how hands did."""

    index: int
    time: float
    true_label: str | None
    prediction: GraspPrediction
    chosen: str
    outcomes: tuple[HandOutcome, ...]
    source: str = ""
    preliminary: dict[str, dict[str, float]] = field(default_factory=dict)

    def success(self, hand: str) -> bool | None:
        """Whether ``hand``'s trial succeeded (None when it did not run)."""
        for o in self.outcomes:
            if o.hand == hand:
                return None if o.result is None else bool(o.result.success)
        return None


@dataclass(frozen=True)
class SessionEnded:
    """The session closes: frames seen and dropped."""

    frames: int
    dropped: int


@runtime_checkable
class Sink(Protocol):
    """Anything that consumes a session's events (all hooks are called in event order)."""

    def begin(self, event: SessionStarted) -> None:
        """The session starts."""

    def on_stream(self, event: StreamStarted) -> None:
        """A glove stream starts."""

    def on_frame(self, event: FrameProcessed) -> None:
        """A glove frame went through the pipeline."""

    def on_grasp(self, event: GraspRecognised) -> None:
        """A grasp was recognised; its trials follow."""

    def on_trial(self, event: TrialDone) -> None:
        """One hand's trial finished (or was skipped)."""

    def end(self, event: SessionEnded) -> None:
        """The session ends: finish files."""
