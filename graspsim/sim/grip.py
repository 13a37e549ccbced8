"""Grasp-force control: after the fingers close on the object, squeeze with a bounded grip force.

Instead of driving the targets past the stall at full motor torque (18-46 N on a 20 g bead,
which squirts it out), each finger in contact presses with the normal force that friction
needs to carry the object's weight plus the disturbance load, times a safety factor::

    F_finger = safety * m * (g + a) / (mu * n_fingers)

(n fingers each holding mu*F against the load m*(g + a)). Every joint of a touching finger,
from the base to the touching link, gets the torque limit ``F_finger * r`` where ``r`` is the
moment arm of the contact about that joint's axis, plus the torque that holds the finger's
own links against gravity; the targets stay a fixed angle beyond the stalled posture, so
each motor saturates at its limit: a force-limited squeeze. Joints of fingers that do not
touch keep a small holding torque.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspsim.sim import control
from graspsim.sim.engine import Engine as World


@dataclass(frozen=True)
class GripPlan:
    """Force limits chosen for a squeeze, over the world's joint_names."""

    forces: np.ndarray
    finger_force: float  # N each touching finger is sized to press with
    touching: tuple[str, ...]  # fingers in contact


def finger_force(mass: float, load_accel: float, mu: float, n_fingers: int,
                 safety: float, gravity: float = 9.81) -> float:
    """Normal force (N) per finger so that n fingers' friction holds m*(g + a) times safety."""
    if mu <= 0 or n_fingers < 1:
        return 0.0
    return safety * mass * (gravity + load_accel) / (mu * n_fingers)


def gravity_torques(world: World) -> np.ndarray:
    """|torque| (N m) each joint needs to hold its finger's outer links against gravity now."""
    hand = world.hand
    axes = world.joint_axes()
    g = np.array([0.0, 0.0, -world.settings.gravity])
    out = np.zeros(len(world.joint_names))
    for finger in hand.fingers:
        chain = list(finger.joints)
        links = [hand.joint(j).child for j in chain]
        coms = world.link_coms(links)
        masses = world.link_masses(links)
        for k, j in enumerate(chain):
            if j not in world.joint_names:
                continue
            origin, axis = axes[j]
            torque = sum(np.cross(coms[i] - origin, masses[i] * g) for i in range(k, len(links)))
            out[world.joint_names.index(j)] = abs(float(np.dot(torque, axis)))
    return out


def grip_forces(world: World, load_accel: float, safety: float = 2.0,
                hold_fraction: float = 0.05) -> GripPlan:
    """Joint torque limits that make every touching finger press with ``finger_force``.

    ``hold_fraction`` of each joint's effort limit is the floor (fingers hold their posture
    against their own weight and keep contact); the hand's own effort limits cap it.
    """
    hand = world.hand
    effort = np.array([j.effort for j in hand.joints], dtype=float)
    forces = effort * hold_fraction
    links = hand.finger_chains()
    contacts = world.contacts()
    fingers: dict[str, list] = {}
    for c in contacts:
        if c.link in links:
            fingers.setdefault(links[c.link][0], []).append(c)
    mu = world.object_friction[0] * world.settings.hand_friction
    force = finger_force(world.object_mass(), load_accel, mu, len(fingers), safety,
                         world.settings.gravity)
    axes = world.joint_axes()
    index = {n: k for k, n in enumerate(world.joint_names)}
    for c in contacts:
        if c.link not in links:
            continue
        _, chain = links[c.link]
        share = force / len(fingers[links[c.link][0]])  # the finger's force over its points
        for j in chain:
            if j not in index:
                continue
            origin, axis = axes[j]
            arm = float(np.linalg.norm(np.cross(c.position - origin, axis)))
            forces[index[j]] += share * arm
    forces += gravity_torques(world) * 1.5
    forces = np.minimum(forces, effort)
    return GripPlan(forces, force, tuple(sorted(fingers)))


def regulated_squeeze(world: World, preshape, closed, amount: float, steps: int,
                      load_accel: float, safety: float = 2.0,
                      effort_scale: float = 1.0) -> GripPlan:
    """Squeeze toward targets ``amount`` rad past the stall with force-limited motors."""
    grip = grip_forces(world, load_accel, safety)
    cap = np.array([j.effort for j in world.hand.joints], dtype=float) * effort_scale
    forces = np.minimum(grip.forces, cap)
    targets = control.squeeze_targets(world, preshape, closed, amount)
    world.set_joint_targets(targets, forces=forces)
    world.step(steps)
    return GripPlan(forces, grip.finger_force, grip.touching)
