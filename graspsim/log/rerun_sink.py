"""The rerun sink: pipeline events → one .rrd (and optionally an mp4), nothing else consulted.

One 3D scene per hand (``world/<hand>``). While the glove drives the hands, each frame's joint
targets are buffered and turned into link transforms by batched numpy forward kinematics at
flush time; a trial arrives as a sampled trace in its TrialDone event. Every hand's trial
starts at the session time of the recognised grasp, so the viewer shows the hands grasping
side by side; the session clock then moves on by the longest trial. Timelines: ``step``
(rows logged) and ``sim_time`` (s).

With a live target (``live``, graspsim.log.live) the same entities and blueprint also stream
to a viewer: the blueprint is sent when the hands are known, and buffered frames are sent
every ``live_flush_s`` of wall time, so the viewer trails the glove by about that much.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from graspsim.hands.kinematics import HandKinematics
from graspsim.hands.spec import HandSpec
from graspsim.log.events import (
    FrameProcessed,
    GraspRecognised,
    SessionEnded,
    SessionStarted,
    StreamStarted,
    TrialDone,
)
from graspsim.log.live import LiveTarget
from graspsim.log.rerun_writer import RerunWriter, entity_part
from graspsim.log.trial import log_trace

#: Glove frames buffered before the following trajectory is sent.
FLUSH_FRAMES = 2000


class RerunSink:
    """A pipeline Sink writing one .rrd per run (``every``: trial samples per physics step).

    ``path`` may be None when ``live`` is given (stream only); ``live_flush_s`` is the
    longest wall time a glove frame waits in the buffer while streaming.
    """

    def __init__(self, path: str | Path | None, video: str | Path | None = None,
                 every: int = 6, probabilities_every: int = 2, video_every: int = 8,
                 pose_rate_hz: float = 60.0, live: LiveTarget | None = None,
                 live_flush_s: float = 0.25):
        self.path = Path(path) if path is not None else None
        self.writer = RerunWriter(self.path, live=live)
        self.live = self.writer.live
        self.live_flush_s = float(live_flush_s)
        self._last_flush = time.perf_counter()
        self.every, self.probabilities_every = int(every), int(probabilities_every)
        self.video_every = int(video_every)
        self.video = None
        if video:
            from graspsim.log.video import VideoWriter

            self.video = VideoWriter(video, fps=240.0 / self.video_every)
        self.step, self.clock = 0, 0.0
        self._hands: dict[str, HandSpec] = {}
        self._kin: dict[str, HandKinematics] = {}
        self._base: dict[str, np.ndarray] = {}
        self._follow: dict[str, list[np.ndarray]] = {}
        self._follow_steps: list[int] = []
        self._follow_times: list[float] = []
        self._rate = 100.0
        #: hand link poses while following are logged at about this rate (joint angles at
        #: every frame): enough for the 3D view, a quarter of the cost at 240 Hz
        self.pose_rate_hz = float(pose_rate_hz)
        self._pose_every = 1
        self._phase = None
        self._grasp: tuple[int, float] | None = None  # start step and clock of the trials
        self._longest = 0
        self._dt = 1.0 / 240.0
        self._scene_object: dict[str, str] = {}
        #: wall time spent logging trials, for benchmarks
        self.trial_log_seconds = 0.0

    # ------------------------------------------------------------------ Sink hooks
    def begin(self, event: SessionStarted) -> None:
        """Log every hand's geometry; remember where its base link sits."""
        for info in event.hands:
            self.writer.add_hand(info.name, info.spec.urdf_path)
            self._hands[info.name] = info.spec
            self._kin[info.name] = HandKinematics(info.spec)
            self._base[info.name] = np.asarray(info.base, dtype=float)
            self._follow[info.name] = []
        self.writer.text(f"session: hands {', '.join(h.name for h in event.hands)}")
        if self.live is not None:  # the viewer gets the layout before the first frame
            for info in event.hands:
                self.writer.declare_joint_group(info.name)
            self.writer.send_blueprint()

    def on_stream(self, event: StreamStarted) -> None:
        """A new glove stream (file or device) starts."""
        self._end_grasp()
        self._rate = event.rate_hz
        self._pose_every = max(1, int(round(self._rate / self.pose_rate_hz)))
        self.writer.set_time(self.step, self.clock)
        self.writer.text(f"stream: {event.source or 'glove'} at {event.rate_hz:g} Hz")
        self._phase = None

    def on_frame(self, event: FrameProcessed) -> None:
        """Buffer one glove frame: joint angles of every hand, probabilities, phase changes."""
        self._end_grasp()
        self.step += 1
        self.clock += 1.0 / self._rate
        writer = self.writer
        writer.set_time(self.step, self.clock)
        pose_frame = self.step % self._pose_every == 0
        for name, q in event.targets.items():
            if pose_frame:
                self._follow[name].append(q)
            writer.joint_angles(name, self._hands[name].joint_names, q)
        for name, (coordinates, values) in event.synergy.items():  # --mapping pmd:M
            writer.joint_angles(f"{name}_pmd", coordinates, values)
        if pose_frame:
            self._follow_steps.append(self.step)
            self._follow_times.append(self.clock)
        if self.step % self.probabilities_every == 0 and event.probabilities is not None:
            writer.probabilities(event.probabilities)
        if event.phase != self._phase:
            writer.text(f"glove phase: {event.phase}", level="DEBUG")
            self._phase = event.phase
        if len(self._follow_steps) * self._pose_every >= FLUSH_FRAMES or (
                self.live is not None
                and time.perf_counter() - self._last_flush >= self.live_flush_s):
            self._flush_follow()

    def on_grasp(self, event: GraspRecognised) -> None:
        """A recognised grasp: its trials start at this step and time."""
        self._end_grasp()
        self._flush_follow()
        self.writer.set_time(self.step, self.clock)
        p = event.prediction.probabilities.get(event.prediction.label, 0.0)
        self.writer.text(f"grasp {event.index}: true {event.true_label or '?'}, recognised "
                         f"{event.prediction.label} (p={p:.2f}), pre-shape {event.chosen}")
        self._grasp, self._longest = (self.step, self.clock), 0

    def on_trial(self, event: TrialDone) -> None:
        """Log one hand's trial from the grasp's start (or why it did not run)."""
        t0 = time.perf_counter()
        outcome = event.outcome
        start_step, start_clock = self._grasp or (self.step, self.clock)
        if outcome.result is None or event.trace is None:
            self.writer.set_time(start_step, start_clock)
            why = outcome.skipped or "not traced"
            self.writer.text(f"{outcome.hand}: no trial ({why})", level="WARN")
            return
        self._log_grasp_postures(outcome, start_step, start_clock)
        trace = event.trace
        new_object = self._scene_object.get(outcome.hand) != trace.object  # mesh once per change
        self._scene_object[outcome.hand] = trace.object
        longest = log_trace(self.writer, outcome.hand, self._hands[outcome.hand], trace,
                            outcome.result, start_step, start_clock,
                            event.object_spec if new_object else None, self._kin[outcome.hand])
        self._longest = max(self._longest, longest)
        self._dt = trace.timestep
        if self.video is not None:
            for image in trace.images:
                self.video.write(image)
        self.trial_log_seconds += time.perf_counter() - t0

    def _log_grasp_postures(self, outcome, start_step: int, start_clock: float) -> None:
        """The glove's mapped grasp and the tried one: verdicts (text), closed postures."""
        self.writer.set_time(start_step, start_clock)
        r = outcome.result
        tried = "held" if r.success else r.reason
        if outcome.mapped is not None:
            m = outcome.mapped
            self.writer.text(f"{outcome.hand}: mapped grasp {'held' if m.success else m.reason}"
                             f"; refined ({r.plan_source} plan {r.plan_id}) {tried}")
        for label, posture in (("mapped", outcome.mapped_closed), ("tried", outcome.closed)):
            for joint, value in sorted((posture or {}).items()):
                self.writer.scalar(f"grasp_postures/{entity_part(outcome.hand)}/{label}/"
                                   f"{entity_part(joint)}", float(value))

    def end(self, event: SessionEnded | None = None) -> None:
        """Send what is buffered and finish the file (and the video); idempotent."""
        self._end_grasp()
        self._flush_follow()
        self.writer.close()
        if self.video is not None:
            self.video.close()

    close = end

    # ------------------------------------------------------------------ internals
    def _end_grasp(self) -> None:
        """After a grasp's trials, move the session clock on by the longest one."""
        if self._grasp is None:
            return
        start_step, start_clock = self._grasp
        self.step = start_step + self._longest + 1
        self.clock = start_clock + self._longest * self._dt
        self.writer.set_time(self.step, self.clock)
        self.writer.flush()
        self._grasp = None

    def _flush_follow(self) -> None:
        self._last_flush = time.perf_counter()
        if not self._follow_steps:
            if self.live is not None:
                self.writer.flush()  # joint angles and probabilities logged since
            return
        for name, rows in self._follow.items():
            if not rows:
                continue
            poses = self._kin[name].link_poses(np.asarray(rows))
            base = self._base[name]
            self.writer.link_pose_columns(name, self._follow_steps, self._follow_times,
                                          {link: base @ m for link, m in poses.items()})
            rows.clear()
        self._follow_steps.clear()
        self._follow_times.clear()
        self.writer.flush()
