"""Log a pipeline session to rerun (and optionally mp4): hands following the glove, trials.

One 3D scene per hand (``world/<hand>``). While the glove drives the hands, each frame's joint
targets are buffered and turned into link transforms by batched numpy forward kinematics at
flush time; during a trial the world's ``on_step`` observer samples joint angles, palm and
object poses every ``every`` physics steps. Every hand's trial starts at the session time of
the recognised grasp, so the viewer shows the hands grasping side by side; the session clock
then moves on by the longest trial. Timelines: ``step`` (rows logged) and ``sim_time`` (s).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from graspsim.hands.kinematics import HandKinematics
from graspsim.hands.transforms import transform
from graspsim.log.rerun_sink import RerunSink
from graspsim.log.trial import TrialRecorder

#: Glove frames buffered before the following trajectory is sent.
FLUSH_FRAMES = 2000


class SessionLogger:
    """The sink a :class:`~graspsim.pipeline.Session` writes to: one .rrd per run."""

    def __init__(self, path: str | Path, video: str | Path | None = None, every: int = 6,
                 probabilities_every: int = 2, video_every: int = 8,
                 pose_rate_hz: float = 60.0):
        self.path = Path(path)
        self.sink = RerunSink(self.path)
        self.every, self.probabilities_every = int(every), int(probabilities_every)
        self.video_every = int(video_every)
        self.video = None
        if video:
            from graspsim.log.video import VideoWriter

            self.video = VideoWriter(video, fps=240.0 / self.video_every)
        self.step, self.clock = 0, 0.0
        self._kin: dict[str, HandKinematics] = {}
        self._base: dict[str, np.ndarray] = {}
        self._palm_from_link: dict[str, np.ndarray] = {}
        self._follow: dict[str, list[np.ndarray]] = {}
        self._follow_steps: list[int] = []
        self._follow_times: list[float] = []
        self._rate = 100.0
        #: hand link poses while following are logged at about this rate (joint angles at
        #: every frame): enough for the 3D view, a quarter of the cost at 240 Hz
        self.pose_rate_hz = float(pose_rate_hz)
        self._pose_every = 1
        self._phase = None
        self._pending: list[tuple[str, TrialRecorder]] = []
        self._scene_object: dict[str, str] = {}
        #: wall time spent logging trials (sampling observers excluded), for benchmarks
        self.trial_log_seconds = 0.0

    # ------------------------------------------------------------------ session hooks
    def begin_session(self, session) -> None:
        """Log every hand's geometry; remember how to place its links in the world."""
        for name, driver in session.drivers.items():
            hand = driver.hand
            self.sink.add_hand(name, hand.urdf_path)
            self._kin[name] = HandKinematics(hand)
            link_from_palm = transform(*hand.palm_frame)
            self._palm_from_link[name] = np.linalg.inv(link_from_palm)
            self._base[name] = driver.world.palm_matrix() @ self._palm_from_link[name]
            self._follow[name] = []
            driver.observer_factory = self.trial_observer
        self.sink.text(f"session: hands {', '.join(session.drivers)}")

    def begin_stream(self, session, source: str) -> None:
        """A new glove stream (file or device) starts."""
        self._rate = session.rate_hz
        self._pose_every = max(1, int(round(self._rate / self.pose_rate_hz)))
        self.sink.set_time(self.step, self.clock)
        self.sink.text(f"stream: {source or 'glove'} at {session.rate_hz:g} Hz")
        self._phase = None

    def log_frame(self, session, frame, human22, targets, prediction) -> None:
        """Buffer one glove frame: joint angles of every hand, probabilities, phase changes."""
        self.step += 1
        self.clock += 1.0 / self._rate
        sink = self.sink
        sink.set_time(self.step, self.clock)
        pose_frame = self.step % self._pose_every == 0
        for name, q in targets.items():
            if pose_frame:
                self._follow[name].append(q)
            sink.joint_angles(name, session.drivers[name].hand.joint_names, q)
            coords = getattr(session.drivers[name].mapping, "last_coordinates", None)
            if coords is not None:  # --mapping pmd:M: the hand's PMD coordinates
                sink.joint_angles(f"{name}_pmd", session.drivers[name].mapping.coordinate_names,
                                  coords)
        if pose_frame:
            self._follow_steps.append(self.step)
            self._follow_times.append(self.clock)
        if self.step % self.probabilities_every == 0:
            current = session.online.current()
            if current is not None:
                sink.probabilities(current.probabilities)
        phase = session.online.segmenter.state
        if phase != self._phase:
            sink.text(f"glove phase: {phase}", level="DEBUG")
            self._phase = phase
        if len(self._follow_steps) * self._pose_every >= FLUSH_FRAMES:
            self._flush_follow()

    def trial_observer(self, hand: str, world):
        """An ``on_step`` observer that samples the trial every ``every`` steps."""
        recorder = TrialRecorder(hand, world, self.every, video=self.video,
                                 video_every=self.video_every, kinematics=self._kin[hand])
        self._pending.append((hand, recorder))
        return recorder.observer()

    def log_event(self, session, event) -> None:
        """Log a recognised grasp and every hand's trial, all starting at the grasp's time."""
        self._flush_follow()
        t0 = time.perf_counter()
        sink = self.sink
        sink.set_time(self.step, self.clock)
        p = event.prediction.probabilities.get(event.prediction.label, 0.0)
        sink.text(f"grasp {event.index}: true {event.true_label or '?'}, recognised "
                  f"{event.prediction.label} (p={p:.2f}), pre-shape {event.chosen}")
        start_step, start_clock = self.step, self.clock
        longest = 0
        pending = dict(self._pending)
        self._pending.clear()
        for outcome in event.outcomes:
            if outcome.hand not in pending or outcome.result is None:
                sink.text(f"{outcome.hand}: no trial ({outcome.skipped})", level="WARN")
                continue
            recorder = pending[outcome.hand]
            name = recorder.world.object.name
            new_object = self._scene_object.get(outcome.hand) != name  # mesh once per change
            self._scene_object[outcome.hand] = name
            longest = max(longest, recorder.log(sink, outcome.result, start_step, start_clock,
                                                log_object=new_object))
        dt = 1.0 / 240.0
        if pending:
            dt = next(iter(pending.values())).world.settings.timestep
        self.step = start_step + longest + 1
        self.clock = start_clock + longest * dt
        sink.set_time(self.step, self.clock)
        sink.flush()
        self.trial_log_seconds += time.perf_counter() - t0

    def _flush_follow(self) -> None:
        if not self._follow_steps:
            return
        for name, rows in self._follow.items():
            if not rows:
                continue
            poses = self._kin[name].link_poses(np.asarray(rows))
            base = self._base[name]
            self.sink.link_pose_columns(name, self._follow_steps, self._follow_times,
                                        {link: base @ m for link, m in poses.items()})
            rows.clear()
        self._follow_steps.clear()
        self._follow_times.clear()
        self.sink.flush()

    def close(self) -> None:
        """Send what is buffered and finish the file (and the video)."""
        self._flush_follow()
        self.sink.close()
        if self.video is not None:
            self.video.close()
