"""Log one physics trial's trace into a rerun writer: link and object poses, contacts, result.

``log_trace`` turns a :class:`~graspsim.sim.trace.TrialTrace` (plain sampled data) into link
transforms by batched numpy forward kinematics and sends them as columns, starting at a given
step and time; it never sees the world the trial ran in.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from graspsim.hands.kinematics import HandKinematics
from graspsim.hands.spec import HandSpec
from graspsim.log.live import LiveStream, LiveTarget
from graspsim.log.rerun_writer import RerunWriter
from graspsim.model.transforms import matrix_to_quat, transform
from graspsim.sim.trace import TrialTrace


def log_trace(writer: RerunWriter, scene: str, hand: HandSpec, trace: TrialTrace, result,
              start_step: int, start_clock: float, object_spec=None,
              kinematics: HandKinematics | None = None) -> int:
    """Send a trial's samples and result from ``start_step``/``start_clock``; returns steps."""
    if len(trace.steps) == 0:
        return 0
    kinematics = kinematics or HandKinematics(hand)
    dt = trace.timestep
    first = int(trace.steps[0])
    rel = trace.steps - first
    steps, times = start_step + rel, start_clock + rel * dt
    writer.set_time(start_step, start_clock)
    if object_spec is not None:
        writer.set_object(scene, object_spec)
    poses = kinematics.link_poses(trace.joints)
    palm_link = trace.palm @ np.linalg.inv(transform(*hand.palm_frame))
    writer.link_pose_columns(scene, steps, times,
                             {link: palm_link @ m for link, m in poses.items()})
    writer.joint_angle_columns(scene, hand.joint_names, steps, times, trace.joints)
    frames = trace.object_pose
    quats = matrix_to_quat(frames)
    for k in range(len(frames)):
        writer.set_time(int(steps[k]), float(times[k]))
        writer.object_pose(scene, frames[k, :3, 3], quats[k])
    for c in trace.contacts:
        at = c.step - first
        writer.set_time(int(start_step + at), float(start_clock + at * dt))
        writer.contacts(scene, c.positions, c.normals, c.forces)
    at = 0
    for phase, stats in result.phases.items():
        writer.set_time(int(start_step + at), float(start_clock + at * dt))
        writer.text(f"{scene}: trial phase {phase} ({stats.steps} steps)", level="DEBUG")
        at += stats.steps
    end = int(rel[-1])
    writer.set_time(int(start_step + end), float(start_clock + end * dt))
    writer.result(scene, result)
    return end


def write_trial_rrd(path: str | Path | None, hand: HandSpec, trace: TrialTrace, result,
                    object_spec=None, live: LiveTarget | None = None,
                    announce: Callable[[LiveStream], None] | None = None) -> Path | None:
    """A new .rrd at ``path`` holding one trial (``graspsim trial --rrd``), and/or the same
    recording streamed to the ``live`` viewer (``announce`` gets the started stream)."""
    with RerunWriter(path, live=live) as writer:
        if writer.live is not None and announce is not None:
            announce(writer.live)
        writer.add_hand(hand.name, hand.urdf_path)
        if writer.live is not None:  # the viewer gets its layout first
            writer.declare_joint_group(hand.name)
            writer.send_blueprint()
        log_trace(writer, hand.name, hand, trace, result, 0, 0.0, object_spec)
    return Path(path) if path is not None else None
