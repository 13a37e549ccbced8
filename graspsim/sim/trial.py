"""The grasp-trial protocol: reset, place, pre-shape, approach, close, squeeze, lift, hold, disturb.

``run_trial`` receives a World that already holds a hand and an object (it never builds
one) and the plan to run (it never chooses one): callers go through the trial request of
``sim/request.py``, which chooses the plan, applies world overrides and keeps the worlds.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, fields

import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.errors import DivergenceError, UnknownNameError
from graspsim.sim import control
from graspsim.sim.disturbance import disturbance_test, motion_between, relative_pose
from graspsim.sim.engine import Engine as World
from graspsim.sim.grip import regulated_squeeze
from graspsim.sim.parameters import PARAMETERS
from graspsim.sim.planner import GraspPlan
from graspsim.sim.results import PhaseStats, Quality, TrialResult
from graspsim.sim.symmetry import NO_SYMMETRY, symmetry_of
from graspsim.sim.verdict import disturbance_verdict, lift_verdict
from graspsim.types import GRASP_TYPES

GRIP_MODES = ("plan", "force", "position")


@dataclass(frozen=True)
class TrialConfig:
    """Protocol parameters (SI units; angles in degrees where named so)."""

    accel: float = 9.81  # m/s^2 of the disturbance force m*a
    max_displacement: float = 0.02  # m, object relative to the palm
    max_rotation_deg: float = 15.0
    lift_height: float = 0.10
    lift_speed: float = 0.4  # m/s
    #: m/s^2 the lift speeds up and slows down at (a trapezoidal profile, the palm target
    #: moved every 2 steps; sim/control.py ramp_palm), about what an arm does
    lift_accel: float = 4.0
    hold_time: float = 0.5  # s
    approach_speed: float = 0.4  # m/s
    stop_on_contact: bool = True  # the approach stops when the hand first touches the object
    settle_steps: int = 8  # steps after placing the object and pre-shaping
    close_max_time: float = 0.8  # s
    stall_velocity: float = 0.3  # rad/s: all joints slower than this = stalled
    squeeze: float = 0.3  # rad the targets move further in after the stall
    squeeze_steps: int = 24
    disturbance_time: float = 0.2  # s per direction
    effort_scale: float = 1.0  # multiplies the hand's motor torque limits
    jitter_xy: float = 0.002  # m, uniform object position jitter (seeded)
    jitter_yaw_deg: float = 2.0  # uniform object yaw jitter (seeded)
    check_every: int = 8  # steps between contact/stall checks
    #: ``plan``: what the plan says (GraspPlan.grip); ``force``: after the stall each touching
    #: finger is torque-capped at the grip force friction needs for m*(g + accel) times
    #: ``grip_safety`` (sim/grip.py); ``position``: targets ``squeeze`` rad past the stall at
    #: the full (scaled) motor torque, as before issue 12
    grip: str = "plan"
    grip_safety: float = 2.0
    #: rad the force-limited targets sit past the stalled posture. 0: an impedance hold, the
    #: fingers keep the contact posture and yield above the grip-force torque (measured on
    #: searched SAH chuck plans of pen_cap: 0 holds, 0.05-0.1 rad throws the cap out, the
    #: capped torque includes the fingers' gravity share and pushes unbalanced)
    grip_overshoot: float = 0.0
    #: rotation about an object's axis of symmetry does not count (sim/symmetry.py)
    symmetric_rotation: bool = True

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name in PARAMETERS:  # every numeric field is declared in sim/parameters.py
                PARAMETERS[f.name].check(getattr(self, f.name), "trial config")
        if self.grip not in GRIP_MODES:
            raise UnknownNameError("grip control", self.grip, GRIP_MODES)


def _phase(world: World, start_steps: int, start_time: float) -> PhaseStats:
    return PhaseStats(world.steps - start_steps, time.perf_counter() - start_time)


def _contact_summary(world: World):
    contacts = world.contacts()
    per_link: dict[str, int] = {}
    force: dict[str, float] = {}
    for c in contacts:
        per_link[c.link] = per_link.get(c.link, 0) + 1
        force[c.link] = force.get(c.link, 0.0) + c.normal_force
    return contacts, per_link, force


def _quality(world: World, contacts, mu: float) -> Quality | None:
    from graspsim.sim.quality import grasp_quality

    if not contacts:
        return None
    points = np.array([c.position for c in contacts])
    normals = np.array([c.normal for c in contacts])
    q = grasp_quality(points, normals, world.object_com(), world.object.max_radius, mu)
    return Quality(float(q.epsilon), float(q.volume), bool(q.force_closure), int(q.n_contacts))


def run_trial(world: World, grasp_type: str, plan: GraspPlan, *,
              config: TrialConfig | None = None, rng: np.random.Generator | None = None,
              seed: int | None = None) -> TrialResult:
    """Run one full grasp trial of ``plan`` in ``world`` and report what happened.

    ``plan`` gives the pre-shape, closed posture and palm pose (``sim/request.py`` chooses
    it); ``rng`` drives the object pose jitter (default: ``np.random.default_rng(seed)``).
    """
    if grasp_type not in GRASP_TYPES:
        raise UnknownNameError("grasp type", grasp_type, GRASP_TYPES)
    if not isinstance(plan, GraspPlan):
        raise TypeError(f"run_trial needs a GraspPlan, got {type(plan).__name__}")
    cfg = config or TrialConfig()
    symmetry = symmetry_of(world.object) if cfg.symmetric_rotation else NO_SYMMETRY
    rng = rng if rng is not None else np.random.default_rng(seed)
    dt = world.settings.timestep
    phases: dict[str, PhaseStats] = {}
    state = {"lift": (0.0, 0.0), "directions": {}, "per_link": {}, "force": {}, "quality": None}

    def finish(success: bool, reason: str | None, detail: str = "") -> TrialResult:
        lift_d, lift_r = state["lift"]
        return TrialResult(
            hand=world.hand.name, object=world.object.name, grasp_type=grasp_type, seed=seed,
            success=success, reason=reason, lift_displacement=lift_d, lift_rotation=lift_r,
            directions=state["directions"], contacts_per_link=state["per_link"],
            normal_force_per_link=state["force"], quality=state["quality"], phases=phases,
            accel=cfg.accel, detail=detail)

    try:
        s0, t0 = world.steps, time.perf_counter()
        world.reset()
        phases["reset"] = _phase(world, s0, t0)

        s0, t0 = world.steps, time.perf_counter()
        rest_xyz, rest_quat = world.object.rest_pose
        jitter = np.array([*rng.uniform(-cfg.jitter_xy, cfg.jitter_xy, 2), 0.0])
        yaw = Rotation.from_euler("z", rng.uniform(-cfg.jitter_yaw_deg, cfg.jitter_yaw_deg),
                                  degrees=True)
        quat = (yaw * Rotation.from_quat(rest_quat)).as_quat()
        world.place_object((np.asarray(rest_xyz) + jitter, quat))
        phases["place"] = _phase(world, s0, t0)

        s0, t0 = world.steps, time.perf_counter()
        start = plan.start_position()
        world.teleport_hand(start, plan.palm_orientation)
        world.set_joint_positions(plan.preshape)
        world.set_joint_targets(plan.preshape, effort_scale=cfg.effort_scale)
        world.step(cfg.settle_steps)
        phases["preshape"] = _phase(world, s0, t0)

        s0, t0 = world.steps, time.perf_counter()
        control.move_palm(world, start, plan.palm_position, plan.palm_orientation,
                          cfg.approach_speed, batch=cfg.check_every,
                          stop_on_contact=cfg.stop_on_contact)
        phases["approach"] = _phase(world, s0, t0)

        s0, t0 = world.steps, time.perf_counter()
        if plan.sweep_time > 0:
            control.sweep_targets(world, plan.preshape, plan.closed, plan.sweep_time,
                                  cfg.effort_scale, batch=cfg.check_every)
        _, touched = control.close_until_stall(world, plan.closed, cfg.effort_scale,
                                  max_steps=int(round(cfg.close_max_time / dt)),
                                  batch=cfg.check_every, stall_velocity=cfg.stall_velocity)
        phases["close"] = _phase(world, s0, t0)

        s0, t0 = world.steps, time.perf_counter()
        grip = plan.grip if cfg.grip == "plan" else cfg.grip
        if grip == "force":
            regulated_squeeze(world, plan.preshape, plan.closed, cfg.grip_overshoot,
                              cfg.squeeze_steps,
                              cfg.accel, cfg.grip_safety, cfg.effort_scale)
        else:
            control.squeeze(world, plan.preshape, plan.closed, cfg.squeeze, cfg.squeeze_steps,
                            cfg.effort_scale)
        contacts, state["per_link"], state["force"] = _contact_summary(world)
        state["quality"] = _quality(world, contacts, world.object_friction[0])
        phases["squeeze"] = _phase(world, s0, t0)
        if not contacts and not touched:
            return finish(False, "no_contact")

        s0, t0 = world.steps, time.perf_counter()
        grasped = relative_pose(world)
        palm_xyz = world.palm_target[0]
        control.ramp_palm(world, palm_xyz, palm_xyz + np.array([0.0, 0.0, cfg.lift_height]),
                          world.palm_target[1], cfg.lift_speed, cfg.lift_accel)
        phases["lift"] = _phase(world, s0, t0)

        s0, t0 = world.steps, time.perf_counter()
        control.hold_palm(world, int(round(cfg.hold_time / dt)))
        state["lift"] = motion_between(grasped, relative_pose(world), symmetry)
        phases["hold"] = _phase(world, s0, t0)
        lift_d, lift_r = state["lift"]
        reason = lift_verdict(lift_d, lift_r, world.has_contact(), cfg.max_displacement,
                              cfg.max_rotation_deg)
        if reason is not None:
            return finish(False, reason)
        if grasp_type == "hook":
            return finish(True, None)

        s0, t0 = world.steps, time.perf_counter()
        held = world.save()
        try:
            state["directions"] = disturbance_test(
                world, held, cfg.accel, int(round(cfg.disturbance_time / dt)),
                cfg.max_displacement, cfg.max_rotation_deg, symmetry=symmetry)
        finally:
            world.forget(held)
        phases["disturbance"] = _phase(world, s0, t0)
        reason = disturbance_verdict(state["directions"])
        return finish(reason is None, reason)
    except DivergenceError as exc:
        world.set_gravity(True)
        return finish(False, "diverged", str(exc))
