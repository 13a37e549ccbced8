"""Record one physics trial into a rerun sink: sampled link and object poses, contacts, result.

``TrialRecorder.observer()`` is a ``World.on_step`` callable that samples joint angles, palm
and object poses every ``every`` steps (cheap readouts only; quaternions are made in bulk
later); ``TrialRecorder.log()`` turns the samples into link transforms by batched numpy
forward kinematics and sends them as columns, starting at a given step and time.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.hands.kinematics import HandKinematics
from graspsim.hands.transforms import transform


class TrialRecorder:
    """Samples one trial of one hand in one world, then logs it to a RerunSink scene."""

    def __init__(self, scene: str, world, every: int = 6, contacts_every: int = 8,
                 video=None, video_every: int = 8,
                 kinematics: HandKinematics | None = None):
        self.scene, self.world, self.every = scene, world, int(every)
        self.contacts_every = int(contacts_every)
        self.video, self.video_every = video, int(video_every)
        self.kinematics = kinematics or HandKinematics(world.hand)
        self.palm_from_link = np.linalg.inv(transform(*world.hand.palm_frame))
        self.steps: list[int] = []
        self.q: list[np.ndarray] = []
        self.palm: list[np.ndarray] = []
        self.object: list[np.ndarray] = []
        self.contacts: list[tuple[int, list]] = []

    def observer(self):
        """The ``World.on_step`` callable that fills this recorder."""
        next_at = [self.world.steps]
        frames_per_video = max(1, self.video_every // self.every)

        def observe(w) -> None:
            if w.steps < next_at[0]:
                return
            next_at[0] = w.steps + self.every
            self.steps.append(w.steps)
            self.q.append(w.joint_array())
            self.palm.append(w.palm_matrix())
            self.object.append(w.object_matrix())
            if len(self.steps) % self.contacts_every == 0:
                contacts = w.contacts()
                if contacts:
                    self.contacts.append((w.steps, contacts))
            if self.video is not None and len(self.steps) % frames_per_video == 0:
                from graspsim.sim.render import camera_image

                self.video.write(camera_image(w.client, w.object_com(), 0.45, width=320,
                                              height=240))

        return observe

    def log(self, sink, result, start_step: int, start_clock: float,
            log_object: bool = True) -> int:
        """Send the samples and the result from ``start_step``/``start_clock``; returns steps."""
        if not self.steps:
            return 0
        scene, world = self.scene, self.world
        dt = world.settings.timestep
        first = self.steps[0]
        rel = np.asarray(self.steps) - first
        steps, times = start_step + rel, start_clock + rel * dt
        sink.set_time(start_step, start_clock)
        if log_object:
            sink.set_object(scene, world.object)
        q = np.asarray(self.q)
        poses = self.kinematics.link_poses(q)
        palm_link = np.asarray(self.palm) @ self.palm_from_link
        sink.link_pose_columns(scene, steps, times,
                               {link: palm_link @ m for link, m in poses.items()})
        sink.joint_angle_columns(scene, world.hand.joint_names, steps, times, q)
        frames = np.asarray(self.object)
        quats = Rotation.from_matrix(frames[:, :3, :3]).as_quat()
        for k in range(len(frames)):
            sink.set_time(int(steps[k]), float(times[k]))
            sink.object_pose(scene, frames[k, :3, 3], quats[k])
        for s, contacts in self.contacts:
            sink.set_time(int(start_step + s - first), float(start_clock + (s - first) * dt))
            sink.contacts(scene, [c.position for c in contacts], [c.normal for c in contacts],
                          [c.normal_force for c in contacts])
        at = 0
        for phase, stats in result.phases.items():
            sink.set_time(int(start_step + at), float(start_clock + at * dt))
            sink.text(f"{scene}: trial phase {phase} ({stats.steps} steps)", level="DEBUG")
            at += stats.steps
        end = int(rel[-1])
        sink.set_time(int(start_step + end), float(start_clock + end * dt))
        sink.result(scene, result)
        return end


def record_trial(path, world, run):
    """Run ``run()`` (a trial in ``world``) while recording it to a new .rrd at ``path``."""
    from graspsim.log.rerun_sink import RerunSink

    scene = world.hand.name
    with RerunSink(path) as sink:
        sink.add_hand(scene, world.hand.urdf_path)
        recorder = TrialRecorder(scene, world)
        world.on_step = recorder.observer()
        try:
            result = run()
        finally:
            world.on_step = None
        recorder.log(sink, result, 0, 0.0)
    return result
