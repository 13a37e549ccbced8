"""RerunSink consumes pipeline events only: driven here by a hand-made list, with no Session."""

from __future__ import annotations

import numpy as np
from rerun.chunk import RrdReader

from graspsim.hands import load_hand
from graspsim.log import RerunSink
from graspsim.log.events import (
    FrameProcessed,
    GraspRecognised,
    HandInfo,
    HandOutcome,
    SessionEnded,
    SessionStarted,
    Sink,
    StreamStarted,
    TrialDone,
)
from graspsim.sim.results import PhaseStats, TrialResult
from graspsim.sim.trace import TraceContacts, TrialTrace
from graspsim.types import GloveFrame, GraspPrediction


def _events(hand):
    n = len(hand.joint_names)
    yield SessionStarted((HandInfo("bh3", hand, np.eye(4)),))
    yield StreamStarted("hand-made", 50.0)
    for i in range(20):
        frame = GloveFrame(i / 50.0, i, np.zeros(22), (), "rad")
        yield FrameProcessed(frame, np.zeros(22), {"bh3": np.full(n, 0.01 * i)},
                             {"power": 0.2 + 0.03 * i, "hook": 0.8 - 0.03 * i},
                             "rest" if i < 10 else "hold")
    grasp = GraspRecognised(0, 0.4, "power", GraspPrediction("power", {"power": 0.8}, 0.4),
                            "power", "hand-made")
    yield grasp
    steps = np.arange(0, 60, 6)
    palm = np.tile(np.eye(4), (len(steps), 1, 1))
    obj = np.tile(np.eye(4), (len(steps), 1, 1))
    obj[:, 2, 3] = np.linspace(0.0, 0.1, len(steps))  # the object rises 10 cm
    contacts = (TraceContacts(24, np.zeros((2, 3)), np.tile([0.0, 0.0, 1.0], (2, 1)),
                              np.array([1.0, 2.0])),)
    trace = TrialTrace("bh3", "ball_80", 1 / 240, steps, np.zeros((len(steps), n)), palm, obj,
                       contacts)
    result = TrialResult("bh3", "ball_80", "power", 0, True, None, 0.001, 0.5, {}, {}, {},
                         None, {"close": PhaseStats(30), "lift": PhaseStats(30)}, 9.81)
    yield TrialDone(grasp, HandOutcome("bh3", "power", "ball_80", result), trace)
    yield SessionEnded(20, 0)


HOOKS = {SessionStarted: "begin", StreamStarted: "on_stream", FrameProcessed: "on_frame",
         GraspRecognised: "on_grasp", TrialDone: "on_trial", SessionEnded: "end"}


def test_rerun_sink_writes_a_recording_from_events_alone(tmp_path):
    hand = load_hand("bh3")
    path = tmp_path / "events.rrd"
    sink = RerunSink(path)
    assert isinstance(sink, Sink)
    for event in _events(hand):
        getattr(sink, HOOKS[type(event)])(event)
    cols: dict[str, list] = {}
    for chunk in RrdReader(path).stream().to_chunks():
        cols.setdefault(chunk.entity_path.lstrip("/"), []).append(chunk.to_record_batch())

    def values(entity, column):
        return [v for b in cols.get(entity, []) if column in b.schema.names
                for cell in b.column(column).to_pylist() if cell for v in cell]

    assert any(e.startswith("world/bh3/links/") for e in cols)
    joint = f"joints/bh3/{hand.joint_names[0]}"
    angles = values(joint, "Scalars:scalars")
    assert len(angles) == 20 + 10  # 20 glove frames, then 10 trial samples
    assert np.isclose(max(angles), 0.19)
    z = np.array(values("world/bh3/object", "Transform3D:translation")).reshape(-1, 3)[:, 2]
    assert np.isclose(z.max() - z.min(), 0.1)
    assert values("results/bh3/success", "Scalars:scalars") == [1.0]
    assert "world/bh3/contacts" in cols
    assert len(values("classifier/power", "Scalars:scalars")) == 10  # every 2nd frame
