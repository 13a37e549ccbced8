"""Glove stream → calibration → recognition → pre-shape → mapping → hands → physics trials.

A :class:`Session` consumes glove frames one at a time (live or replayed). Every frame is
calibrated, completed to a 22-joint human posture, mapped onto each robot hand and sent as
joint targets to that hand's own PyBullet world, where the hand follows the glove. The
online classifier watches the stream; at each hold key frame it names the grasp type, each
robot hand takes the type's pre-shape and the physics trial runs on the session's object.
What happens is told to sinks as events (graspsim.log.events), never as internals.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from graspsim.classify.choice import CONFIDENCE_THRESHOLD, choose_preshape
from graspsim.errors import GraspSimError, UnknownNameError
from graspsim.estimate import HumanPoseCompleter
from graspsim.glove.angles import to_radians
from graspsim.hands import HandSpec, load_hand
from graspsim.log.events import (
    FrameProcessed,
    GraspEvent,
    GraspRecognised,
    HandInfo,
    HandOutcome,
    SessionEnded,
    SessionStarted,
    Sink,
    StreamStarted,
    TrialDone,
)
from graspsim.mapping.joints import JointMapping
from graspsim.model.transforms import transform
from graspsim.seeds import session_trial_seed
from graspsim.types import GRASP_TYPES, UNKNOWN, GloveFrame, GraspPrediction, is_non_grasp


def recording_key(source: str) -> str:
    """A recording's name for seeding: its folder and file name (``demo01/hook_01.csv``)."""
    from pathlib import PurePath

    return "/".join(PurePath(source).parts[-2:]) if source else ""


#: Where a session's trials take their grasp from (plan sources of sim/request.py).
GRASP_SOURCES: tuple[str, ...] = ("glove", "rule", "library", "search")

#: Hands a session drives when none are named.
DEFAULT_HANDS: tuple[str, ...] = ("human", "bh3", "sah")


@dataclass(frozen=True)
class SessionConfig:
    """What a session drives and how it decides."""

    hands: tuple[str, ...] = DEFAULT_HANDS
    object: str | None = None  # None: the recording's object, else the type's default object
    threshold: float = CONFIDENCE_THRESHOLD  # below this class probability: ``unknown``
    #: closing posture of the glove's grasp: "mapped" from the glove (the preliminary grasp of
    #: direct joint mapping), or the grasp "type"'s closed posture
    closing: str = "mapped"
    #: where each trial's grasp comes from (sim/request.py): "glove" (the mapped grasp, refined
    #: by a short search around it; both verdicts are reported), "rule", "library", "search"
    grasp: str = "glove"
    refine_budget: int = 96  # stage-1 candidates of the glove grasp's refining search
    accel: float = 9.81
    seed: int = 0
    #: how a hand follows the glove in its world: "kinematic" sets its joints to the mapped
    #: posture each frame (nothing to collide with, so no physics is needed and it is cheap);
    #: "physics" sends the posture as motor targets and steps the world follow_steps times
    follow: str = "kinematic"
    follow_steps: int = 1
    #: glove → robot: "direct", or "pmd:M" (direct, then the hand's M-PMD space and its box)
    mapping: str = "direct"
    #: sample each trial every trace_every physics steps into the TrialDone event (0: no
    #: trace); render_every > 0 also renders a tiny-renderer image every that many steps
    trace_every: int = 0
    render_every: int = 0

    def __post_init__(self):
        from graspsim.pmd.teleop import parse_mapping_kind

        parse_mapping_kind(self.mapping)
        if self.follow not in ("kinematic", "physics"):
            raise GraspSimError(f"follow: expected 'kinematic' or 'physics', got {self.follow!r}")
        if self.closing not in ("type", "mapped"):
            raise GraspSimError(f"closing: expected 'type' or 'mapped', got {self.closing!r}")
        if self.grasp not in GRASP_SOURCES:
            raise GraspSimError(f"grasp: expected one of {', '.join(GRASP_SOURCES)}, got "
                                f"{self.grasp!r}")
        if self.refine_budget < 1:
            raise GraspSimError(f"refine budget: expected >= 1, got {self.refine_budget}")
        if not 0.0 <= self.threshold <= 1.0:
            raise GraspSimError(f"threshold: expected a probability in [0, 1], got "
                                f"{self.threshold}")


@functools.cache
def _objects_by_type() -> dict[str, tuple[str, ...]]:
    from graspsim.scene import list_objects, load_object

    table: dict[str, list[str]] = {}
    for name in list_objects():
        for grasp_type in load_object(name).grasp_types:
            table.setdefault(grasp_type, []).append(name)
    return {k: tuple(v) for k, v in table.items()}


def default_object_for(grasp_type: str) -> str:
    """The library object a grasp type uses when the session names none."""
    names = _objects_by_type().get(grasp_type)
    if not names:
        raise UnknownNameError(f"object for grasp type {grasp_type}", grasp_type,
                               sorted({n for v in _objects_by_type().values() for n in v}))
    return names[0]


@dataclass(frozen=True)
class HandTrial:
    """What one hand did at one grasp: the trial, its trace, and the glove's own grasp."""

    result: object  # TrialResult of the grasp the session's source gave
    trace: object | None
    mapped: object | None = None  # TrialResult of the mapped grasp unrefined ("glove" only)
    preshape: dict[str, float] | None = None  # the tried plan's postures
    closed: dict[str, float] | None = None


class HandDriver:
    """One hand in its own world, following mapped glove postures; trials via the request door."""

    def __init__(self, hand: HandSpec, mapping: JointMapping, config: SessionConfig):
        from graspsim.sim.request import TrialRunner
        from graspsim.sim.world import World

        self.hand, self.mapping, self.config = hand, mapping, config
        self.world = World()
        self.world.add_hand(hand)
        self.runner = TrialRunner()
        self.runner.adopt(hand)
        self.targets = np.zeros(len(hand.joint_names))

    def follow(self, human22: np.ndarray) -> np.ndarray:
        """Put the hand in the mapped posture (see SessionConfig.follow); returns the targets."""
        self.targets = self.mapping.full(human22)
        if self.config.follow == "kinematic":
            self.world.set_joint_positions(self.targets)
        else:
            self.world.set_joint_targets(self.targets)
            self.world.step(self.config.follow_steps)
        return self.targets

    def joint_positions(self) -> np.ndarray:
        """Current joint angles over the hand's joint names."""
        return self.world.joint_array()

    def base_matrix(self) -> np.ndarray:
        """World from the hand's base link in its following world."""
        return self.world.palm_matrix() @ np.linalg.inv(transform(*self.hand.palm_frame))

    def request(self, grasp_type: str, obj, preshape: dict[str, float],
                closed: dict[str, float] | None, seed: int, source: str):
        """The trial request of one grasp: the glove's postures, the session's plan source."""
        from graspsim.sim.request import TrialRequest, glove_search
        from graspsim.sim.trial import TrialConfig

        self.runner.adopt(obj)
        search = None
        if source == "glove":
            search = glove_search(self.config.refine_budget)
        return TrialRequest(self.hand.name, obj.name, grasp_type, seed, plan=source,
                            preshape=preshape, closed=closed,
                            config=TrialConfig(accel=self.config.accel), search=search,
                            search_seed=seed % (2 ** 31))

    def trial(self, grasp_type: str, obj, preshape: dict[str, float],
              closed: dict[str, float] | None, seed: int) -> HandTrial:
        """Run the grasp's trial with the session's plan source (SessionConfig.grasp).

        ``glove``: the mapped grasp (the rule's palm pose with the glove's pre-shape and closed
        posture) is tried as it is, then refined by a short search around it, whose plan is
        the trial; ``rule``/``library``/``search`` ignore the glove's postures.
        """
        from graspsim.sim.trace import TraceRecorder

        source = self.config.grasp
        mapped = None
        if source == "glove":
            as_mapped = self.request(grasp_type, obj, preshape, closed, seed, "rule")
            mapped_plan = self.runner.resolve(as_mapped)
            mapped = self.runner.run(as_mapped, resolved=mapped_plan)
        glove = source == "glove"
        request = self.request(grasp_type, obj, preshape if glove else None,
                               closed if glove else None, seed, source)
        resolved = self.runner.resolve(request)
        recorder = None
        if self.config.trace_every > 0:
            recorder = TraceRecorder(self.runner.world(request), self.config.trace_every,
                                     render_every=self.config.render_every)
        if (mapped is not None and recorder is None
                and resolved.plan_id == mapped_plan.plan_id):
            result = replace(mapped, plan_source=resolved.source)  # the same trial again
        else:
            result = self.runner.run(request, observer=recorder.observer() if recorder else None,
                                     resolved=resolved)
        return HandTrial(result, recorder.trace() if recorder else None, mapped,
                         dict(resolved.plan.preshape), dict(resolved.plan.closed))

    def close(self) -> None:
        """Close every world of this hand."""
        self.world.close()
        self.runner.close()


def build_mappings(hands: Iterable[str], kind: str = "direct") -> dict[str, JointMapping]:
    """Load each named hand and compile its glove mapping (``direct`` or ``pmd:M``)."""
    from graspsim.pmd.teleop import mapping_for

    out = {}
    for name in hands:
        hand = load_hand(name)
        out[hand.name] = mapping_for(hand, kind)
    return out


class Session:
    """Drives hands from a glove stream and runs a trial at each recognised grasp."""

    def __init__(self, config: SessionConfig, classifier, sinks: Sequence[Sink] = (),
                 on_event: Callable[[GraspEvent], None] | None = None):
        self.config = config
        self.classifier = classifier
        self.sinks = list(sinks)
        self.on_event = on_event
        self.mappings = build_mappings(config.hands, config.mapping)
        self.drivers = {name: HandDriver(m.hand, m, config) for name, m in self.mappings.items()}
        self.events: list[GraspEvent] = []
        self.frames = 0
        self.dropped = 0
        self.unknown = 0
        self.no_grasp = 0  # holds the classifier called a non-grasp class ("rest"): no trial
        self.online = None
        self._labels: str | None = None
        self._object_hint: str | None = None
        self._source = ""
        self._grasps_in_stream = 0
        self._objects: dict[str, object] = {}
        self._emit("begin", SessionStarted(tuple(
            HandInfo(name, d.hand, d.base_matrix()) for name, d in self.drivers.items())))

    def _emit(self, hook: str, event) -> None:
        for sink in self.sinks:
            getattr(sink, hook)(event)

    def begin(self, channels: tuple[str, ...], rate_hz: float, calibration=None,
              units: str = "raw", label: str | None = None, object_name: str | None = None,
              source: str = "") -> None:
        """Start a new stream (a file, a glove): its layout, rate, calibration and context."""
        from graspsim.classify.online import OnlineGraspClassifier

        self.channels = tuple(channels)
        self.calibration = calibration
        self.units = units
        self.rate_hz = float(rate_hz)
        angle_units = "rad" if (calibration is not None or units in ("rad", "deg")) else "raw"
        self.online = OnlineGraspClassifier.from_model(self.classifier, rate_hz, self.channels,
                                                       None, angle_units)
        self.completer = HumanPoseCompleter(self.channels)
        self._labels, self._object_hint, self._source = label, object_name, source
        self._grasps_in_stream = 0
        self._emit("on_stream", StreamStarted(source, self.rate_hz))

    # ------------------------------------------------------------------ per frame
    def angles(self, values: np.ndarray) -> np.ndarray:
        """Calibrated joint angles (radians) over the session's channels."""
        return to_radians(values, self.units, self.channels, self.calibration, strict=False)

    def push(self, frame: GloveFrame) -> GraspEvent | None:
        """Process one glove frame; returns a GraspEvent when a grasp was recognised and tried."""
        if frame.values is None or not np.all(np.isfinite(frame.values)):
            self.dropped += 1
            return None
        self.frames += 1
        angles = self.angles(frame.values)
        human22 = self.completer.complete(angles)
        targets = {name: d.follow(human22) for name, d in self.drivers.items()}
        prediction = self.online.push(angles, frame.time)
        if self.sinks:
            current = self.online.current()
            synergy = {name: (d.mapping.coordinate_names, d.mapping.last_coordinates)
                       for name, d in self.drivers.items()
                       if getattr(d.mapping, "last_coordinates", None) is not None}
            self._emit("on_frame", FrameProcessed(
                frame, human22, targets, None if current is None else current.probabilities,
                self.online.segmenter.state, synergy))
        if prediction is None:
            return None
        if is_non_grasp(prediction.label):
            self.no_grasp += 1  # a still hand or an idle class: nothing to try
            return None
        return self._grasp(prediction, human22, frame.time)

    def _object(self, name: str):
        from graspsim.scene import load_object

        if name not in self._objects:
            self._objects[name] = load_object(name)
        return self._objects[name]

    def _grasp(self, prediction: GraspPrediction, human22: np.ndarray, t: float) -> GraspEvent:
        p_best = max(prediction.probabilities.values())
        chosen = prediction.label if p_best >= self.config.threshold else UNKNOWN
        if chosen == UNKNOWN:
            self.unknown += 1
        recognised = GraspRecognised(len(self.events), float(t), self._labels, prediction,
                                     chosen, self._source)
        self._emit("on_grasp", recognised)
        object_name = self.config.object or self._object_hint
        in_stream, self._grasps_in_stream = self._grasps_in_stream, self._grasps_in_stream + 1
        outcomes, preliminary = [], {}
        for driver in self.drivers.values():
            # the trial's seed depends on (session seed, recording, grasp in it, hand) only, so
            # a hand's results do not change when other hands or recordings join the session
            seed = session_trial_seed(self.config.seed, recording_key(self._source), in_stream,
                                      driver.hand.name)
            outcome, trace, spec = self._hand_trial(driver, prediction, chosen, object_name,
                                                    human22, preliminary, seed)
            outcomes.append(outcome)
            self._emit("on_trial", TrialDone(recognised, outcome, trace, spec))
        event = GraspEvent(recognised.index, recognised.time, self._labels, prediction, chosen,
                           tuple(outcomes), source=self._source, preliminary=preliminary)
        self.events.append(event)
        if self.on_event is not None:
            self.on_event(event)
        return event

    def _hand_trial(self, driver: HandDriver, prediction: GraspPrediction, chosen: str,
                    object_name: str | None, human22: np.ndarray, preliminary: dict,
                    seed: int):
        hand, name = driver.hand, driver.hand.name
        mapped = dict(zip(hand.independent_joints,
                          driver.mapping.independent(human22).tolist(), strict=True))
        preliminary[name] = mapped
        kind, preshape = choose_preshape(prediction, hand, self.config.threshold)
        grasp_type = kind if kind in GRASP_TYPES else None
        obj = object_name or (default_object_for(grasp_type) if grasp_type else None)
        if grasp_type is None and obj is not None:
            grasp_type = self._object(obj).grasp_types[0]
        if grasp_type is None or obj is None:
            return (HandOutcome(name, chosen, obj, None,
                                "grasp type unknown and no object given"), None, None)
        closed = mapped if self.config.closing == "mapped" else None
        try:
            spec = self._object(obj)
            done = driver.trial(grasp_type, spec, preshape, closed, seed)
        except GraspSimError as exc:
            return HandOutcome(name, grasp_type, obj, None, str(exc)), None, None
        return (HandOutcome(name, grasp_type, obj, done.result, mapped=done.mapped,
                            preshape=done.preshape, closed=done.closed,
                            mapped_closed=None if done.mapped is None else closed or None),
                done.trace, spec)

    # ------------------------------------------------------------------ streams
    def run(self, frames: Iterable[GloveFrame], realtime: bool = False,
            labels: Sequence[str] | None = None) -> list[GraspEvent]:
        """Consume frames until the source ends; paced to their timestamps when ``realtime``.

        ``labels`` (one per frame, by sequence number) says what each frame truly shows,
        for streams that hold several grasps (a synthetic session).
        """
        if self.online is None:
            raise GraspSimError("Session.run: call begin() with the stream's layout first")
        start_wall, start_time = None, None
        found = []
        for frame in frames:
            if realtime:
                if start_wall is None:
                    start_wall, start_time = time.perf_counter(), frame.time
                delay = (frame.time - start_time) - (time.perf_counter() - start_wall)
                if delay > 0:
                    time.sleep(delay)
            if labels is not None and 0 <= frame.seq < len(labels):
                self._labels = labels[frame.seq]
            event = self.push(frame)
            if event is not None:
                found.append(event)
        return found

    def run_source(self, source) -> list[GraspEvent]:
        """Begin a SessionSource (graspsim.pipeline.sources), run it to its end, close it."""
        try:
            self.begin(source.channels, source.rate_hz, source.calibration, source.units,
                       source.label, source.object, source.name)
            return self.run(source.frames, realtime=source.realtime, labels=source.labels)
        finally:
            source.close()

    def close(self) -> None:
        """Close every world and end the sinks (idempotent)."""
        for d in self.drivers.values():
            d.close()
        sinks, self.sinks = self.sinks, []
        for sink in sinks:
            sink.end(SessionEnded(self.frames, self.dropped))

    def __enter__(self) -> Session:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
