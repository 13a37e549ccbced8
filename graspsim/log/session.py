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
from scipy.spatial.transform import Rotation

from graspsim.hands.kinematics import HandKinematics
from graspsim.hands.transforms import transform
from graspsim.log.rerun_sink import RerunSink

#: Glove frames buffered before the following trajectory is sent.
FLUSH_FRAMES = 2000


class _TrialSamples:
    """What the observer saw of one trial: steps, joint angles, palm and object poses."""

    def __init__(self):
        self.steps: list[int] = []
        self.q: list[np.ndarray] = []
        self.palm: list[np.ndarray] = []
        self.object: list[np.ndarray] = []
        self.contacts: list[tuple[int, list]] = []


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
        self._pending: list[tuple[str, object, _TrialSamples]] = []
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
        samples = _TrialSamples()
        self._pending.append((hand, world, samples))
        next_at = [world.steps]
        video = self.video

        def observe(w) -> None:
            if w.steps < next_at[0]:
                return
            next_at[0] = w.steps + self.every
            samples.steps.append(w.steps)
            samples.q.append(w.joint_array())
            samples.palm.append(w.palm_matrix())
            samples.object.append(w.object_matrix())  # quaternions in bulk when logged
            if len(samples.steps) % 8 == 0:
                contacts = w.contacts()
                if contacts:
                    samples.contacts.append((w.steps, contacts))
            if video is not None and (w.steps // self.every) % max(
                    1, self.video_every // self.every) == 0:
                from graspsim.sim.render import camera_image

                video.write(camera_image(w.client, w.object_com(), 0.45, width=320,
                                         height=240))

        return observe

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
        pending = {hand: (world, samples) for hand, world, samples in self._pending}
        self._pending.clear()
        for outcome in event.outcomes:
            if outcome.hand not in pending or outcome.result is None:
                sink.text(f"{outcome.hand}: no trial ({outcome.skipped})", level="WARN")
                continue
            world, samples = pending[outcome.hand]
            longest = max(longest, self._log_trial(outcome, world, samples, start_step,
                                                   start_clock))
        dt = 1.0 / 240.0
        if pending:
            dt = next(iter(pending.values()))[0].settings.timestep
        self.step = start_step + longest + 1
        self.clock = start_clock + longest * dt
        sink.set_time(self.step, self.clock)
        sink.flush()
        self.trial_log_seconds += time.perf_counter() - t0

    def _log_trial(self, outcome, world, samples: _TrialSamples, start_step: int,
                   start_clock: float) -> int:
        sink, hand = self.sink, outcome.hand
        if not samples.steps:
            return 0
        first = samples.steps[0]
        dt = world.settings.timestep
        rel = np.asarray(samples.steps) - first
        sink.set_time(start_step, start_clock)
        if self._scene_object.get(hand) != world.object.name:  # the mesh once per change
            sink.set_object(hand, world.object)
            self._scene_object[hand] = world.object.name
        q = np.asarray(samples.q)
        poses = self._kin[hand].link_poses(q)
        palm_link = np.asarray(samples.palm) @ self._palm_from_link[hand]
        steps = start_step + rel
        times = start_clock + rel * dt
        sink.link_pose_columns(hand, steps, times,
                               {link: palm_link @ m for link, m in poses.items()})
        sink.joint_angle_columns(hand, world.hand.joint_names, steps, times, q)
        frames = np.asarray(samples.object)
        quats = Rotation.from_matrix(frames[:, :3, :3]).as_quat()
        for k in range(len(frames)):
            sink.set_time(int(steps[k]), float(times[k]))
            sink.object_pose(hand, frames[k, :3, 3], quats[k])
        for s, contacts in samples.contacts:
            sink.set_time(int(start_step + s - first), float(start_clock + (s - first) * dt))
            sink.contacts(hand, [c.position for c in contacts], [c.normal for c in contacts],
                          [c.normal_force for c in contacts])
        result = outcome.result
        at = 0
        for phase, stats in result.phases.items():
            sink.set_time(int(start_step + at), float(start_clock + at * dt))
            sink.text(f"{hand}: trial phase {phase} ({stats.steps} steps)", level="DEBUG")
            at += stats.steps
        end = int(rel[-1])
        sink.set_time(int(start_step + end), float(start_clock + end * dt))
        sink.result(hand, result)
        return end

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
