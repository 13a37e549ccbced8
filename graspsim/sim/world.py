"""The PyBullet engine: one DIRECT client holding a table, a hand and an object, named readouts.

The hand is loaded with a free base and held by a ``JOINT_FIXED`` constraint whose target the
caller moves (facts.md section 7: a ``useFixedBase`` body cannot be moved by a constraint).
Couplings are enforced in the position controller: a follower's target is
``ratio * leader target + offset`` (URDF ``<mimic>`` is ignored by pybullet). Joint and palm
targets are remembered so that ``restore`` can re-send them (``restoreState`` does not).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import numpy as np

from graspsim.errors import DivergenceError, SimulationError
from graspsim.model.transforms import matrix_to_quat
from graspsim.sim.bullet import camera_image, connect_direct, load_urdf, pybullet
from graspsim.sim.engine import Contact, PhysicsSettings, Pose, Snapshot

__all__ = ["Contact", "PhysicsSettings", "Pose", "Snapshot", "World"]


def _frame(xyz, quat) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = np.reshape(pybullet.getMatrixFromQuaternion(quat), (3, 3))
    t[:3, 3] = xyz
    return t


def _pose(frame: np.ndarray) -> Pose:
    return frame[:3, 3].copy(), matrix_to_quat(frame)


class World:
    """One pybullet DIRECT client with a table plane at z = 0, a hand and an object.

    ``on_step``: an optional observer called with the world at the end of every ``step()``
    call (after all the steps of that call, divergence checked); None costs nothing.
    """

    on_step: Callable[[World], None] | None = None
    engine = "pybullet"

    def __init__(self, settings: PhysicsSettings | None = None):
        self.settings = settings or PhysicsSettings()
        self.client = connect_direct()
        self.steps = 0
        self.hand = None
        self.object = None
        self.hand_id: int | None = None
        self.object_id: int | None = None
        self._palm_cid: int | None = None
        self._base: Snapshot | None = None
        s = self.settings
        self._call(pybullet.setPhysicsEngineParameter, fixedTimeStep=s.timestep,
                   numSolverIterations=s.solver_iterations, deterministicOverlappingPairs=1)
        self.set_gravity(True)
        plane = self._call(pybullet.createCollisionShape, pybullet.GEOM_PLANE)
        self.table_id = self._call(pybullet.createMultiBody, 0, plane)
        self._call(pybullet.changeDynamics, self.table_id, -1, lateralFriction=0.5)

    # ------------------------------------------------------------------ lifecycle
    def _call(self, fn, *args, **kwargs):
        return fn(*args, physicsClientId=self.client, **kwargs)

    def close(self) -> None:
        """Disconnect the physics client (idempotent)."""
        if self.client is not None and self.client >= 0:
            try:
                pybullet.disconnect(physicsClientId=self.client)
            finally:
                self.client = -1

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):  # a forgotten world still frees its client
        try:
            self.close()
        except Exception:  # noqa: BLE001 - interpreter shutdown
            pass

    def set_gravity(self, on: bool) -> None:
        """Switch gravity (along -z) on or off."""
        self._call(pybullet.setGravity, 0.0, 0.0, -self.settings.gravity if on else 0.0)

    # ------------------------------------------------------------------ loading
    def add_hand(self, hand, palm_pose: Pose | None = None) -> int:
        """Load a HandSpec with a free base held by a fixed constraint; returns the body id."""
        if self.hand_id is not None:
            raise SimulationError("this world already holds a hand")
        self._invalidate()
        self.hand = hand
        body = self._call(load_urdf, str(hand.urdf_path), [0, 0, 1.0],
                          flags=pybullet.URDF_MAINTAIN_LINK_ORDER)
        self.hand_id = body
        names = {}
        self._link_index = {self._call(pybullet.getBodyInfo, body)[0].decode(): -1}
        for i in range(self._call(pybullet.getNumJoints, body)):
            info = self._call(pybullet.getJointInfo, body, i)
            names[info[1].decode()] = i
            self._link_index[info[12].decode()] = i
        missing = [n for n in hand.joint_names if n not in names]
        if missing:
            raise SimulationError(f"{hand.urdf_path}: joints {missing} not in the URDF")
        self._link_name = {i: n for n, i in self._link_index.items()}
        self.joint_names = tuple(hand.joint_names)
        self.joint_ids = [names[n] for n in self.joint_names]
        self._zero_velocities = [[0.0] for _ in self.joint_ids]
        self._joint_pos = {n: k for k, n in enumerate(self.joint_names)}
        self._effort = np.array([j.effort for j in hand.joints], dtype=float)
        self._velocity = np.array([j.velocity for j in hand.joints], dtype=float)
        self._tip_links = [self._link_index[f.tip_link] for f in hand.fingers]
        self._tip_points = [np.asarray(f.tip_point, dtype=float) for f in hand.fingers]
        self.finger_names = tuple(f.name for f in hand.fingers)
        # frames: palm frame <- palm link <- base inertial frame
        inertial = self._call(pybullet.getDynamicsInfo, body, -1)
        self._link_from_inertial = _frame(inertial[3], inertial[4])
        xyz, rpy = hand.palm_frame
        self._link_from_palm = _frame(xyz, pybullet.getQuaternionFromEuler(rpy))
        self._inertial_from_palm = np.linalg.inv(self._link_from_inertial) @ self._link_from_palm
        self._palm_from_inertial = np.linalg.inv(self._inertial_from_palm)
        self._palm_to_inertial = (list(self._palm_from_inertial[:3, 3]),
                                  list(matrix_to_quat(self._palm_from_inertial)))
        for link in self._link_index.values():
            self._call(pybullet.changeDynamics, body, link,
                       lateralFriction=self.settings.hand_friction)
            if link >= 0 and self.settings.min_link_inertia > 0:
                inertia = self._call(pybullet.getDynamicsInfo, body, link)[2]
                floor = self.settings.min_link_inertia
                if min(inertia) < floor:
                    self._call(pybullet.changeDynamics, body, link,
                               localInertiaDiagonal=[max(v, floor) for v in inertia])
        if self.settings.hand_spinning_friction > 0:
            self.set_link_contact(spinning_friction=self.settings.hand_spinning_friction)
        self._joint_targets = np.zeros(len(self.joint_names))
        self._joint_forces = self._effort.copy()
        pose = palm_pose or (np.array([0.0, 0.0, 0.5]), np.array([0.0, 0.0, 0.0, 1.0]))
        self._palm_target = (np.asarray(pose[0], float), np.asarray(pose[1], float))
        cx, cq = self._inertial_target(*self._palm_target)
        self._palm_cid = self._call(pybullet.createConstraint, body, -1, -1, -1,
                                    pybullet.JOINT_FIXED, [0, 0, 0], [0, 0, 0], cx,
                                    childFrameOrientation=cq)
        self.teleport_hand(*self._palm_target)
        self.set_joint_positions(np.zeros(len(self.joint_names)))
        self.set_joint_targets(np.zeros(len(self.joint_names)))
        return body

    def add_object(self, obj, pose: Pose | None = None,
                   friction: tuple[float, float, float] | None = None) -> int:
        """Load an ObjectSpec at ``pose`` (its rest pose by default); returns the body id."""
        if self.object_id is not None:
            raise SimulationError("this world already holds an object")
        self._invalidate()
        self.object = obj
        body = self._call(load_urdf, str(obj.urdf_path), [0, 0, 0.2])
        self.object_id = body
        inertial = self._call(pybullet.getDynamicsInfo, body, -1)
        self._obj_link_from_inertial = _frame(inertial[3], inertial[4])
        self.set_object_friction(friction or obj.friction)
        self.place_object(pose or obj.rest_pose)
        return body

    def set_object_friction(self, friction: tuple[float, float, float]) -> None:
        """Set the object's lateral, spinning and rolling friction."""
        lateral, spinning, rolling = (float(v) for v in friction)
        self.object_friction = (lateral, spinning, rolling)
        self._call(pybullet.changeDynamics, self.object_id, -1, lateralFriction=lateral,
                   spinningFriction=spinning, rollingFriction=rolling)

    # ------------------------------------------------------------------ state
    def _invalidate(self) -> None:
        if self._base is not None:
            self.forget(self._base)
        self._base = None

    def reset(self) -> None:
        """Return to the state saved at the first reset after loading (restoreState path)."""
        if self._base is None:
            self._base = self.save()
        else:
            self.restore(self._base)
        self.set_gravity(True)

    def save(self) -> Snapshot:
        """Save the physics state with the current targets."""
        state = self._call(pybullet.saveState)
        return Snapshot(state, self._joint_targets.copy(), self._joint_forces.copy(),
                        (self._palm_target[0].copy(), self._palm_target[1].copy()))

    def restore(self, snap: Snapshot) -> None:
        """Restore a snapshot and re-send its motor and constraint targets."""
        self._call(pybullet.restoreState, snap.state)
        self.set_joint_targets(snap.joint_targets, forces=snap.joint_forces)
        self.set_palm_target(*snap.palm_target)

    def forget(self, snap: Snapshot) -> None:
        """Free the memory of a snapshot."""
        self._call(pybullet.removeState, snap.state)

    # ------------------------------------------------------------------ actuation
    def _inertial_target(self, xyz, quat) -> Pose:
        return pybullet.multiplyTransforms(list(xyz), list(quat), *self._palm_to_inertial)

    def set_palm_target(self, xyz, quat, max_force: float | None = None) -> None:
        """Move the target of the constraint that holds the palm frame."""
        self._palm_target = (np.asarray(xyz, float), np.asarray(quat, float))
        cx, cq = self._inertial_target(xyz, quat)
        self._call(pybullet.changeConstraint, self._palm_cid, jointChildPivot=cx,
                   jointChildFrameOrientation=cq,
                   maxForce=max_force or self.settings.palm_max_force)

    def teleport_hand(self, xyz, quat) -> None:
        """Put the palm frame at a pose at once (and the constraint target with it), at rest."""
        cx, cq = self._inertial_target(xyz, quat)
        self._call(pybullet.resetBasePositionAndOrientation, self.hand_id, cx, cq)
        self._call(pybullet.resetBaseVelocity, self.hand_id, [0, 0, 0], [0, 0, 0])
        self.set_palm_target(xyz, quat)

    def full_posture(self, posture: Mapping[str, float] | np.ndarray) -> np.ndarray:
        """A vector over joint_names: from independent joint values (couplings applied) or as is."""
        if isinstance(posture, Mapping):
            return self.hand.expand(posture)
        q = np.asarray(posture, dtype=float)
        if q.shape == (len(self.joint_names),):
            return np.clip(q, self.hand.lower, self.hand.upper)
        return self.hand.expand(q)

    def set_joint_positions(self, posture) -> None:
        """Teleport the joints to a posture (at rest); targets are not changed."""
        q = self.full_posture(posture)
        self._call(pybullet.resetJointStatesMultiDof, self.hand_id, self.joint_ids,
                   [[float(v)] for v in q], targetVelocities=self._zero_velocities)

    def set_joint_targets(self, posture, forces: np.ndarray | None = None,
                          effort_scale: float = 1.0) -> None:
        """Send position targets to every joint (followers get ratio*leader+offset).

        Forces default to the hand spec's effort limits times ``effort_scale``; each joint's
        speed is capped at its velocity limit.
        """
        q = self.full_posture(posture)
        f = self._effort * effort_scale if forces is None else np.asarray(forces, float)
        self._joint_targets, self._joint_forces = q.copy(), f.copy()
        for jid, target, force, vmax in zip(self.joint_ids, q, f, self._velocity, strict=True):
            self._call(pybullet.setJointMotorControl2, self.hand_id, jid,
                       pybullet.POSITION_CONTROL, targetPosition=float(target),
                       force=float(force), maxVelocity=float(vmax))

    @property
    def palm_target(self) -> Pose:
        """The palm-frame pose the holding constraint pulls toward."""
        return self._palm_target[0].copy(), self._palm_target[1].copy()

    @property
    def joint_targets(self) -> np.ndarray:
        """The position targets in force, over joint_names."""
        return self._joint_targets.copy()

    @property
    def joint_forces(self) -> np.ndarray:
        """The motor force limits in force, over joint_names."""
        return self._joint_forces.copy()

    # ------------------------------------------------------------------ stepping
    def step(self, n: int = 1, object_force: np.ndarray | None = None) -> None:
        """Advance n steps (optionally pushing the object's CoM with a world-frame force)."""
        step, cid = pybullet.stepSimulation, self.client
        if object_force is None:
            for _ in range(n):
                step(physicsClientId=cid)
        else:
            force = [float(v) for v in object_force]
            apply, where = pybullet.applyExternalForce, pybullet.getBasePositionAndOrientation
            body, frame = self.object_id, pybullet.WORLD_FRAME
            for _ in range(n):
                apply(body, -1, force, where(body, physicsClientId=cid)[0], frame,
                      physicsClientId=cid)
                step(physicsClientId=cid)
        self.steps += n
        self.check_divergence()
        if self.on_step is not None:
            self.on_step(self)

    def check_divergence(self) -> None:
        """Raise DivergenceError on NaN, runaway speed or an object below the table."""
        s = self.settings
        for name, body in (("object", self.object_id), ("hand", self.hand_id)):
            if body is None:
                continue
            pos = self._call(pybullet.getBasePositionAndOrientation, body)[0]
            vel = self._call(pybullet.getBaseVelocity, body)[0]
            if not all(math.isfinite(v) for v in (*pos, *vel)):
                raise DivergenceError(f"{name} state is not finite after {self.steps} steps")
            speed = math.sqrt(sum(v * v for v in vel))
            if speed > s.max_speed:
                raise DivergenceError(
                    f"{name} speed {speed:.1f} m/s exceeds {s.max_speed} m/s "
                    f"after {self.steps} steps")
            if name == "object" and pos[2] < -s.floor_margin:
                raise DivergenceError(
                    f"object fell through the table (z = {pos[2]:.3f} m) after {self.steps} steps")

    # ------------------------------------------------------------------ readouts
    def joint_positions(self) -> dict[str, float]:
        """Joint angles by name (radians)."""
        return dict(zip(self.joint_names, self.joint_array(), strict=True))

    def joint_array(self) -> np.ndarray:
        """Joint angles over joint_names."""
        states = self._call(pybullet.getJointStates, self.hand_id, self.joint_ids)
        return np.array([s[0] for s in states])

    def joint_velocities(self) -> np.ndarray:
        """Joint velocities over joint_names (rad/s)."""
        states = self._call(pybullet.getJointStates, self.hand_id, self.joint_ids)
        return np.array([s[1] for s in states])

    def palm_pose(self) -> Pose:
        """World pose of the hand's palm frame."""
        xyz, quat = self._call(pybullet.getBasePositionAndOrientation, self.hand_id)
        return _pose(_frame(xyz, quat) @ self._inertial_from_palm)

    def palm_matrix(self) -> np.ndarray:
        """World-from-palm-frame 4x4 transform."""
        xyz, quat = self._call(pybullet.getBasePositionAndOrientation, self.hand_id)
        return _frame(xyz, quat) @ self._inertial_from_palm

    def fingertip_positions(self) -> dict[str, np.ndarray]:
        """World positions of each finger's tip point, by finger name."""
        states = self._call(pybullet.getLinkStates, self.hand_id, self._tip_links,
                            computeForwardKinematics=1)
        out = {}
        for name, state, point in zip(self.finger_names, states, self._tip_points, strict=True):
            out[name] = _frame(state[4], state[5])[:3, :3] @ point + np.asarray(state[4])
        return out

    def link_positions(self) -> dict[str, np.ndarray]:
        """World positions of every hand link frame (URDF link origins), by link name."""
        ids = [i for i in self._link_name if i >= 0]
        states = self._call(pybullet.getLinkStates, self.hand_id, ids, computeForwardKinematics=1)
        out = {self._link_name[-1]: self.palm_matrix() @ np.linalg.inv(self._link_from_palm)}
        out[self._link_name[-1]] = out[self._link_name[-1]][:3, 3]
        for i, state in zip(ids, states, strict=True):
            out[self._link_name[i]] = np.array(state[4])
        return out

    def object_matrix(self) -> np.ndarray:
        """World-from-object-frame 4x4 transform."""
        xyz, quat = self._call(pybullet.getBasePositionAndOrientation, self.object_id)
        return _frame(xyz, quat) @ np.linalg.inv(self._obj_link_from_inertial)

    def object_pose(self) -> Pose:
        """World pose of the object frame (xyz, quaternion xyzw)."""
        return _pose(self.object_matrix())

    def object_com(self) -> np.ndarray:
        """World position of the object's centre of mass."""
        return np.array(self._call(pybullet.getBasePositionAndOrientation, self.object_id)[0])

    def object_velocity(self) -> tuple[np.ndarray, np.ndarray]:
        """Linear (m/s) and angular (rad/s) velocity of the object."""
        lin, ang = self._call(pybullet.getBaseVelocity, self.object_id)
        return np.array(lin), np.array(ang)

    def object_aabb(self) -> tuple[np.ndarray, np.ndarray]:
        """World axis-aligned bounding box of the object."""
        lo, hi = self._call(pybullet.getAABB, self.object_id)
        return np.array(lo), np.array(hi)

    def place_object(self, pose: Pose) -> None:
        """Put the object frame at a pose, at rest."""
        xyz, quat = _pose(_frame(pose[0], pose[1]) @ self._obj_link_from_inertial)
        self._call(pybullet.resetBasePositionAndOrientation, self.object_id, xyz, quat)
        self._call(pybullet.resetBaseVelocity, self.object_id, [0, 0, 0], [0, 0, 0])

    def contacts(self) -> list[Contact]:
        """Hand-object contact points with the hand link name and normal force."""
        points = self._call(pybullet.getContactPoints, self.hand_id, self.object_id)
        return [Contact(self._link_name[c[3]], np.array(c[6]), -np.array(c[7]), float(c[9]))
                for c in points]

    def has_contact(self) -> bool:
        """True when any hand link touches the object."""
        return bool(self._call(pybullet.getContactPoints, self.hand_id, self.object_id))

    def hand_table_contact(self) -> bool:
        """True when the hand touches the table."""
        return bool(self._call(pybullet.getContactPoints, self.hand_id, self.table_id))

    def joint_axes(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """World origin and unit axis of every joint in joint_names (URDF joint frames)."""
        links = [self._link_index[self.hand.joint(n).child] for n in self.joint_names]
        states = self._call(pybullet.getLinkStates, self.hand_id, links,
                            computeForwardKinematics=1)
        out = {}
        for name, jid, state in zip(self.joint_names, self.joint_ids, states, strict=True):
            axis = np.asarray(self._call(pybullet.getJointInfo, self.hand_id, jid)[13], float)
            rot = np.reshape(pybullet.getMatrixFromQuaternion(state[5]), (3, 3))
            out[name] = (np.asarray(state[4], float), rot @ axis)
        return out

    def link_coms(self, links: list[str]) -> list[np.ndarray]:
        """World centre-of-mass positions of hand links, by link name."""
        links = [self._link_index[name] for name in links]
        states = self._call(pybullet.getLinkStates, self.hand_id, links,
                            computeForwardKinematics=1)
        return [np.asarray(s[0], float) for s in states]

    def link_masses(self, links: list[str]) -> list[float]:
        """Masses (kg) of hand links, by link name."""
        links = [self._link_index[name] for name in links]
        return [float(self._call(pybullet.getDynamicsInfo, self.hand_id, i)[0]) for i in links]

    def set_link_contact(self, spinning_friction: float | None = None,
                         stiffness: float | None = None, damping: float | None = None) -> None:
        """Set the spinning (torsional) friction and contact stiffness/damping of the finger pads.

        The pads are each finger's tip link (the link that holds a precision grasp).
        """
        kwargs = {}
        if spinning_friction is not None:
            kwargs["spinningFriction"] = float(spinning_friction)
        if stiffness is not None and damping is not None:
            kwargs.update(contactStiffness=float(stiffness), contactDamping=float(damping))
        for link in self._tip_links:
            if kwargs:
                self._call(pybullet.changeDynamics, self.hand_id, link, **kwargs)

    def object_mass(self) -> float:
        """The object's mass as simulated (kg)."""
        return float(self._call(pybullet.getDynamicsInfo, self.object_id, -1)[0])

    def camera_image(self, target, distance: float, width: int = 320,
                     height: int = 240) -> np.ndarray:
        """An RGB image (H, W, 3) uint8 of the scene from an orbit camera around ``target``."""
        return camera_image(self.client, target, distance, width=width, height=height)
