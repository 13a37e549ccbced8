"""The physics-engine interface: what the trial protocol, the planner's stage 2, the grip
control and the renderer ask of a world, and the engines that provide it.

A world holds a table plane at z = 0, one hand (its palm held by a movable target) and one
object. Two engines implement it: ``pybullet`` (graspsim/sim/world.py, the default) and
``mujoco`` (graspsim/sim/mujoco_world.py, the optional ``graspsim[mujoco]`` extra). Each is
the only module importing its engine; everything else asks a world by name (joints, links,
fingers) through the methods of :class:`Engine`. The settings both engines share are in
:class:`PhysicsSettings`; each engine's own contact and solver choices, with their reasons,
are in graspsim/sim/engine_protocol.yaml; graspsim/sim/engines.py opens a world by name.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Literal, Protocol, get_args

import numpy as np

from graspsim.errors import UnknownNameError

Pose = tuple[np.ndarray, np.ndarray]  # (xyz, quaternion xyzw)

EngineName = Literal["pybullet", "mujoco"]
ENGINES: tuple[str, ...] = get_args(EngineName)
DEFAULT_ENGINE: EngineName = "pybullet"


@dataclass(frozen=True)
class Contact:
    """One hand-object contact point: ``normal`` is a unit vector pointing into the object."""

    link: str
    position: np.ndarray
    normal: np.ndarray
    normal_force: float


@dataclass(frozen=True)
class PhysicsSettings:
    """Engine settings of a world (shared by both engines)."""

    timestep: float = 1.0 / 240.0
    solver_iterations: int = 50
    gravity: float = 9.81
    hand_friction: float = 1.0
    palm_max_force: float = 500.0
    max_speed: float = 20.0  # m/s; faster object or palm counts as divergence
    floor_margin: float = 0.05  # object centre this far below the table top counts as divergence
    #: kg m^2: every hand link's principal inertia is raised to at least this (like a motor's
    #: armature). Gram-light phalanges with 1e-8 kg m^2 leave the solver unable to pass motor
    #: torque through contacts to a 100x heavier object (fingers then press with < 1 N).
    min_link_inertia: float = 1e-4
    #: m: torsional (soft-finger) friction of the fingertip links (pads); pybullet combines it
    #: as s_pad * mu_obj + s_obj * mu_pad (tests/sim/test_grip.py measures the limit it gives).
    #: 0.003: a 5 mm pad under uniform pressure has gamma = 2/3 * mu * a = 2.7 mm at mu 0.8.
    #: On every link it tipped human/can_66 power grasps (7/10 instead of 10/10): pads only.
    hand_spinning_friction: float = 0.003


@dataclass(frozen=True)
class Snapshot:
    """A saved physics state together with the motor and constraint targets in force then.

    ``state`` is the engine's own handle (a pybullet state id, a MuJoCo state vector).
    """

    state: Any
    joint_targets: np.ndarray
    joint_forces: np.ndarray
    palm_target: Pose


def pad_torsional_friction(pad: float, mu_pad: float, spinning: float, mu_obj: float) -> float:
    """Torsional friction (m) of a pad-object contact: ``pad * mu_obj + spinning * mu_pad``
    (pybullet's combination of two bodies' spinning and lateral coefficients)."""
    return pad * mu_obj + spinning * mu_pad


class Engine(Protocol):
    """A physics world with one hand and one object, asked by name."""

    settings: PhysicsSettings
    engine: str
    hand: Any
    object: Any
    steps: int
    joint_names: tuple[str, ...]
    finger_names: tuple[str, ...]
    object_friction: tuple[float, float, float]
    on_step: Callable[[Any], None] | None

    def close(self) -> None: ...
    def set_gravity(self, on: bool) -> None: ...
    def add_hand(self, hand, palm_pose: Pose | None = None) -> int: ...
    def add_object(self, obj, pose: Pose | None = None,
                   friction: tuple[float, float, float] | None = None) -> int: ...
    def set_object_friction(self, friction: tuple[float, float, float]) -> None: ...
    def reset(self) -> None: ...
    def save(self) -> Snapshot: ...
    def restore(self, snap: Snapshot) -> None: ...
    def forget(self, snap: Snapshot) -> None: ...
    def set_palm_target(self, xyz, quat, max_force: float | None = None) -> None: ...
    def teleport_hand(self, xyz, quat) -> None: ...
    def full_posture(self, posture: Mapping[str, float] | np.ndarray) -> np.ndarray: ...
    def set_joint_positions(self, posture) -> None: ...
    def set_joint_targets(self, posture, forces: np.ndarray | None = None,
                          effort_scale: float = 1.0) -> None: ...
    @property
    def palm_target(self) -> Pose: ...
    @property
    def joint_targets(self) -> np.ndarray: ...
    @property
    def joint_forces(self) -> np.ndarray: ...
    def step(self, n: int = 1, object_force: np.ndarray | None = None) -> None: ...
    def check_divergence(self) -> None: ...
    def joint_positions(self) -> dict[str, float]: ...
    def joint_array(self) -> np.ndarray: ...
    def joint_velocities(self) -> np.ndarray: ...
    def palm_pose(self) -> Pose: ...
    def palm_matrix(self) -> np.ndarray: ...
    def fingertip_positions(self) -> dict[str, np.ndarray]: ...
    def link_positions(self) -> dict[str, np.ndarray]: ...
    def object_matrix(self) -> np.ndarray: ...
    def object_pose(self) -> Pose: ...
    def object_com(self) -> np.ndarray: ...
    def object_velocity(self) -> tuple[np.ndarray, np.ndarray]: ...
    def object_aabb(self) -> tuple[np.ndarray, np.ndarray]: ...
    def place_object(self, pose: Pose) -> None: ...
    def contacts(self) -> list[Contact]: ...
    def has_contact(self) -> bool: ...
    def hand_table_contact(self) -> bool: ...
    def joint_axes(self) -> dict[str, tuple[np.ndarray, np.ndarray]]: ...
    def link_coms(self, links: list[str]) -> list[np.ndarray]: ...
    def link_masses(self, links: list[str]) -> list[float]: ...
    def set_link_contact(self, spinning_friction: float | None = None,
                         stiffness: float | None = None, damping: float | None = None) -> None: ...
    def object_mass(self) -> float: ...
    def camera_image(self, target, distance: float, width: int = 320,
                     height: int = 240) -> np.ndarray: ...


def check_engine(name: str) -> EngineName:
    """``name`` if it is a known engine, else UnknownNameError listing them."""
    if name not in ENGINES:
        raise UnknownNameError("physics engine", name, ENGINES)
    return name  # type: ignore[return-value]
