"""A trial's trace: joint angles, palm and object poses and contacts sampled while it runs.

``TraceRecorder(world, every).observer()`` is a ``World.on_step`` callable that samples cheap
readouts every ``every`` physics steps (and, when asked, a tiny-renderer image every
``render_every`` steps); ``trace()`` freezes what was sampled into a :class:`TrialTrace`, a
plain-data record a logger consumes without ever seeing the world.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TraceContacts:
    """Contact points of one sampled step (world frame)."""

    step: int
    positions: np.ndarray  # (K, 3)
    normals: np.ndarray  # (K, 3)
    forces: np.ndarray  # (K,)


@dataclass(frozen=True)
class TrialTrace:
    """What one trial looked like, sampled every few steps (world steps, not trial-relative)."""

    hand: str
    object: str
    timestep: float
    steps: np.ndarray  # (N,) world step counter of each sample
    joints: np.ndarray  # (N, J) joint angles over the hand's joint names
    palm: np.ndarray  # (N, 4, 4) world from palm frame
    object_pose: np.ndarray  # (N, 4, 4) world from object frame
    contacts: tuple[TraceContacts, ...] = ()
    images: tuple[np.ndarray, ...] = ()  # RGB frames, when rendering was asked for


class TraceRecorder:
    """Samples one trial of ``world`` into a :class:`TrialTrace`."""

    def __init__(self, world, every: int = 6, contacts_every: int = 8, render_every: int = 0):
        self.world, self.every = world, int(every)
        self.contacts_every, self.render_every = int(contacts_every), int(render_every)
        self._steps: list[int] = []
        self._q: list[np.ndarray] = []
        self._palm: list[np.ndarray] = []
        self._object: list[np.ndarray] = []
        self._contacts: list[TraceContacts] = []
        self._images: list[np.ndarray] = []

    def observer(self):
        """The ``World.on_step`` callable that fills this recorder."""
        next_at = [self.world.steps]
        frames_per_image = max(1, self.render_every // self.every) if self.render_every else 0

        def observe(w) -> None:
            if w.steps < next_at[0]:
                return
            next_at[0] = w.steps + self.every
            self._steps.append(w.steps)
            self._q.append(w.joint_array())
            self._palm.append(w.palm_matrix())
            self._object.append(w.object_matrix())
            if len(self._steps) % self.contacts_every == 0:
                contacts = w.contacts()
                if contacts:
                    self._contacts.append(TraceContacts(
                        w.steps, np.array([c.position for c in contacts]),
                        np.array([c.normal for c in contacts]),
                        np.array([c.normal_force for c in contacts])))
            if frames_per_image and len(self._steps) % frames_per_image == 0:
                self._images.append(w.camera_image(w.object_com(), 0.45, width=320, height=240))

        return observe

    def trace(self) -> TrialTrace:
        """The samples so far as a frozen trace."""
        w = self.world
        n = len(w.hand.joint_names)
        return TrialTrace(
            w.hand.name, w.object.name, w.settings.timestep, np.asarray(self._steps, dtype=int),
            np.asarray(self._q).reshape(-1, n), np.asarray(self._palm).reshape(-1, 4, 4),
            np.asarray(self._object).reshape(-1, 4, 4), tuple(self._contacts),
            tuple(self._images))
