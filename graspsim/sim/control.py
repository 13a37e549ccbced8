"""Hand control on a World: palm trajectories, closing until stall, squeezing.

Per-step Python work is kept small: targets are sent once per phase (the palm target once
per batch of steps), and contacts or stall are checked once per batch.
"""

from __future__ import annotations

import numpy as np

from graspsim.sim.engine import Engine as World


def move_palm(world: World, start: np.ndarray, end: np.ndarray, quat: np.ndarray,
              speed: float, batch: int = 4, stop_on_contact: bool = False) -> bool:
    """Drive the palm target in a straight line from start to end at ``speed`` (m/s).

    Returns True when the motion stopped early because the hand touched the object.
    """
    start, end = np.asarray(start, float), np.asarray(end, float)
    distance = float(np.linalg.norm(end - start))
    steps = max(1, int(np.ceil(distance / (speed * world.settings.timestep))))
    done = 0
    while done < steps:
        n = min(batch, steps - done)
        done += n
        world.set_palm_target(start + (end - start) * (done / steps), quat)
        world.step(n)
        if stop_on_contact and world.has_contact():
            return True
    return False


def ramp_distance(t: float, distance: float, speed: float, accel: float) -> float:
    """Distance covered at time ``t`` of a move that speeds up and slows down at ``accel``.

    A trapezoidal speed profile: accelerate at ``accel`` to ``speed``, cruise, decelerate at
    ``accel`` to rest at ``distance`` (a triangle when the move is too short to reach
    ``speed``).
    """
    ramp_time = speed / accel
    ramp = 0.5 * accel * ramp_time**2
    if distance < 2.0 * ramp:
        ramp_time = float(np.sqrt(distance / accel))
        speed, ramp = accel * ramp_time, distance / 2.0
    cruise_time = (distance - 2.0 * ramp) / speed
    if t <= ramp_time:
        return 0.5 * accel * t * t
    if t <= ramp_time + cruise_time:
        return ramp + speed * (t - ramp_time)
    slowing = min(t - ramp_time - cruise_time, ramp_time)
    return min(distance, ramp + speed * cruise_time + speed * slowing
               - 0.5 * accel * slowing**2)


def ramp_duration(distance: float, speed: float, accel: float) -> float:
    """Seconds a :func:`ramp_distance` move of ``distance`` takes."""
    ramp_time = speed / accel
    if distance < speed * ramp_time:
        return 2.0 * float(np.sqrt(distance / accel))
    return 2.0 * ramp_time + (distance - speed * ramp_time) / speed


def ramp_palm(world: World, start: np.ndarray, end: np.ndarray, quat: np.ndarray,
              speed: float, accel: float, batch: int = 2) -> None:
    """Drive the palm target from start to end with a trapezoidal speed profile.

    The target moves every ``batch`` steps along :func:`ramp_distance`, so the palm (and a
    held object) never sees much more than ``accel``. The lift used to move the target in
    13 mm leaps every 8 steps: each leap yanks the palm, an impulse that slipped
    force-limited precision grips (issue 21, shipped SAH plans over 10 seeds: key_plate
    pinch 1/10 with leaps, 10/10 with targets every 2 steps at 1, 4 or 100 m/s^2).
    """
    start, end = np.asarray(start, float), np.asarray(end, float)
    distance = float(np.linalg.norm(end - start))
    if distance <= 0.0:
        return
    dt = world.settings.timestep
    steps = max(1, int(np.ceil(ramp_duration(distance, speed, accel) / dt)))
    done = 0
    while done < steps:
        n = min(batch, steps - done)
        done += n
        s = ramp_distance(done * dt, distance, speed, accel) / distance
        world.set_palm_target(start + (end - start) * min(1.0, s), quat)
        world.step(n)


def hold_palm(world: World, steps: int, batch: int = 60) -> None:
    """Keep the palm target where it is for a number of steps."""
    done = 0
    while done < steps:
        n = min(batch, steps - done)
        world.step(n)
        done += n


def close_until_stall(world: World, closed, effort_scale: float = 1.0, max_steps: int = 240,
                      min_steps: int = 24, batch: int = 8,
                      stall_velocity: float = 0.05) -> tuple[int, bool]:
    """Drive the joints toward the closed posture until they stall.

    Returns the steps taken and whether the hand touched the object at any check.
    """
    world.set_joint_targets(closed, effort_scale=effort_scale)
    taken, touched = 0, False
    while taken < max_steps:
        n = min(batch, max_steps - taken)
        world.step(n)
        taken += n
        touched = touched or world.has_contact()
        if taken >= min_steps and np.max(np.abs(world.joint_velocities())) < stall_velocity:
            break
    return taken, touched


def sweep_targets(world: World, preshape, closed, duration: float, effort_scale: float = 1.0,
                  batch: int = 8) -> int:
    """Move the joint targets along the straight line pre-shape -> closed over ``duration`` s.

    All fingers advance the same fraction of their way at once, so fingers planned to touch
    at the same fraction arrive together. Returns the steps taken.
    """
    q0, q1 = world.full_posture(preshape), world.full_posture(closed)
    steps = max(1, int(round(duration / world.settings.timestep)))
    done = 0
    while done < steps:
        n = min(batch, steps - done)
        done += n
        world.set_joint_targets(q0 + (q1 - q0) * (done / steps), effort_scale=effort_scale)
        world.step(n)
    return steps


def squeeze_targets(world: World, preshape, closed, amount: float) -> np.ndarray:
    """Targets moved ``amount`` rad further in, from the current posture, along the closing way.

    Works on independent joints and re-applies the couplings.
    """
    hand = world.hand
    q_now = world.joint_array()
    ind = [world.joint_names.index(n) for n in hand.independent_joints]
    way = np.sign(world.full_posture(closed) - world.full_posture(preshape))[ind]
    return hand.expand(q_now[ind] + way * amount)


def squeeze(world: World, preshape, closed, amount: float, steps: int,
            effort_scale: float = 1.0) -> None:
    """Push the fingers further in than where they stalled, for a number of steps."""
    world.set_joint_targets(squeeze_targets(world, preshape, closed, amount),
                            effort_scale=effort_scale)
    world.step(steps)
