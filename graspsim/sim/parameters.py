"""Every sweepable trial and world parameter, declared once: name, unit, valid range, target.

An experiment's ``trial:`` block and ``sweep:``, ``graspsim trial --set NAME=VALUE`` and
:class:`~graspsim.sim.trial.TrialConfig` itself all read this table, so a parameter has one
spelling, one unit and one range everywhere. ``trial`` parameters are fields of TrialConfig;
``world`` parameters change the world a trial runs in (:class:`WorldOverrides`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from graspsim.errors import GraspSimError


@dataclass(frozen=True)
class Parameter:
    """One sweepable parameter: its unit, its valid closed range and what it sets."""

    name: str
    unit: str
    low: float
    high: float
    target: str  # "trial" (a TrialConfig field) or "world" (a WorldOverrides field)
    integer: bool = False
    help: str = ""

    def check(self, value: object, where: str = "") -> float | int:
        """``value`` as this parameter's type, or a GraspSimError naming ``where``."""
        place = f"{where}: " if where else ""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise GraspSimError(f"{place}{self.name}: expected a number ({self.unit}), "
                                f"got {value!r}")
        number = float(value)
        if not math.isfinite(number):
            raise GraspSimError(f"{place}{self.name}: expected a finite number, got {value!r}")
        if self.integer and number != int(number):
            raise GraspSimError(f"{place}{self.name}: expected a whole number, got {value!r}")
        if not self.low <= number <= self.high:
            raise GraspSimError(f"{place}{self.name}: expected {self.low:g}..{self.high:g} "
                                f"{self.unit}, got {number:g}")
        return int(number) if self.integer else number


def _p(name, unit, low, high, target="trial", integer=False, help=""):
    return Parameter(name, unit, float(low), float(high), target, integer, help)


#: The table. Ranges keep a trial finite and physical (a 0 m/s lift never ends, a
#: 0-step check never checks); they are wide enough for any protocol of the seed papers.
PARAMETERS: dict[str, Parameter] = {p.name: p for p in (
    _p("accel", "m/s²", 0.0, 500.0, help="disturbance acceleration: force m*a per direction"),
    _p("max_displacement", "m", 1e-4, 0.5, help="object motion relative to the palm allowed"),
    _p("max_rotation_deg", "deg", 0.1, 180.0, help="object rotation relative to the palm allowed"),
    _p("lift_height", "m", 0.0, 1.0, help="how far the palm lifts the object"),
    _p("lift_speed", "m/s", 1e-3, 5.0, help="palm speed of the lift"),
    _p("lift_accel", "m/s²", 1e-2, 100.0, help="palm speed-up and slow-down of the lift"),
    _p("hold_time", "s", 0.0, 10.0, help="hold after the lift"),
    _p("approach_speed", "m/s", 1e-3, 5.0, help="palm speed of the approach"),
    _p("settle_steps", "steps", 0, 1000, integer=True, help="steps after place and pre-shape"),
    _p("close_max_time", "s", 0.01, 10.0, help="longest close before the stall check gives up"),
    _p("stall_velocity", "rad/s", 1e-4, 10.0, help="all joints slower than this: stalled"),
    _p("squeeze", "rad", 0.0, 1.5, help="how far position-grip targets move past the stall"),
    _p("squeeze_steps", "steps", 0, 1000, integer=True, help="steps of the squeeze"),
    _p("disturbance_time", "s", 0.01, 5.0, help="push time per disturbance direction"),
    _p("effort_scale", "1", 0.001, 100.0, help="multiplies the hand's motor torque limits"),
    _p("jitter_xy", "m", 0.0, 0.05, help="uniform object position jitter (seeded)"),
    _p("jitter_yaw_deg", "deg", 0.0, 180.0, help="uniform object yaw jitter (seeded)"),
    _p("check_every", "steps", 1, 240, integer=True, help="steps between contact/stall checks"),
    _p("grip_safety", "1", 0.1, 20.0, help="force grip: margin over the friction-needed force"),
    _p("grip_overshoot", "rad", 0.0, 0.5, help="force grip: targets past the stalled posture"),
    _p("friction_scale", "1", 0.01, 10.0, target="world",
       help="multiplies the object's lateral friction"),
)}

TRIAL_PARAMETERS: tuple[str, ...] = tuple(n for n, p in PARAMETERS.items() if p.target == "trial")
WORLD_PARAMETERS: tuple[str, ...] = tuple(n for n, p in PARAMETERS.items() if p.target == "world")


def parameter(name: str) -> Parameter:
    """The declared parameter called ``name`` (an UnknownNameError otherwise)."""
    from graspsim.errors import UnknownNameError

    if name not in PARAMETERS:
        raise UnknownNameError("parameter", name, tuple(PARAMETERS))
    return PARAMETERS[name]


def check_values(values: dict, where: str = "") -> dict[str, float | int]:
    """Every (name, value) of ``values`` checked against the table, typed."""
    return {name: parameter(name).check(value, where) for name, value in values.items()}


def split_values(values: dict) -> tuple[dict, dict]:
    """(trial values, world values) of a checked mapping of parameter values."""
    trial = {k: v for k, v in values.items() if PARAMETERS[k].target == "trial"}
    world = {k: v for k, v in values.items() if PARAMETERS[k].target == "world"}
    return trial, world


def parse_assignment(text: str) -> tuple[str, float | int]:
    """``NAME=VALUE`` of ``--set`` parsed and checked against the table."""
    name, sep, raw = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise GraspSimError(f"--set {text!r}: expected NAME=VALUE (names: "
                            f"{', '.join(PARAMETERS)})")
    try:
        value = float(raw)
    except ValueError:
        raise GraspSimError(f"--set {text!r}: {raw!r} is not a number") from None
    return name, parameter(name).check(value, "--set")
