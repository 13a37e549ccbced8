"""The outcome of one grasp trial: a frozen, JSON-serialisable dataclass.

Wall-clock times are reported but take no part in equality, so two runs with the same seed
compare equal.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field

#: Failure reasons a trial can report (``lost_under_<dir>`` for each disturbance direction).
DIRECTIONS: tuple[str, ...] = ("+x", "-x", "+y", "-y", "+z", "-z")
FAILURE_REASONS: tuple[str, ...] = (
    "no_contact", "slipped_in_lift", *(f"lost_under_{d}" for d in DIRECTIONS), "diverged")


@dataclass(frozen=True)
class PhaseStats:
    """Simulation steps and wall time spent in one protocol phase."""

    steps: int
    seconds: float = field(default=0.0, compare=False)


@dataclass(frozen=True)
class DirectionResult:
    """Object motion relative to the palm under one disturbance direction."""

    displacement: float  # m
    rotation: float  # degrees
    held: bool


@dataclass(frozen=True)
class Quality:
    """Analytic grasp quality of the contacts at the end of closing."""

    epsilon: float
    volume: float
    force_closure: bool
    n_contacts: int


@dataclass(frozen=True)
class TrialResult:
    """Everything one grasp trial measured."""

    hand: str
    object: str
    grasp_type: str
    seed: int | None
    success: bool
    reason: str | None  # None on success, else one of FAILURE_REASONS
    lift_displacement: float  # m, object relative to the palm over lift + hold
    lift_rotation: float  # degrees
    directions: dict[str, DirectionResult]  # empty when skipped (hook, or failed earlier)
    contacts_per_link: dict[str, int]  # at the end of closing
    normal_force_per_link: dict[str, float]  # N, at the end of closing
    quality: Quality | None
    phases: dict[str, PhaseStats]
    accel: float
    detail: str = ""
    plan_source: str = ""  # rule, library, search, glove, file or given (sim/request.py)
    plan_id: str = ""  # content hash of the plan (of its file for library and file plans)
    engine: str = "pybullet"  # the physics engine that ran it (sim/engine.py ENGINES)

    @property
    def steps(self) -> int:
        """Total simulation steps of the trial."""
        return sum(p.steps for p in self.phases.values())

    @property
    def seconds(self) -> float:
        """Total wall time of the trial."""
        return sum(p.seconds for p in self.phases.values())

    def to_dict(self) -> dict:
        """Plain-JSON dictionary (floats, ints, strings, lists, dicts)."""
        out = asdict(self)
        out["steps"] = self.steps
        out["seconds"] = self.seconds
        return out

    def to_json(self, **kwargs) -> str:
        """The result as a JSON string."""
        return json.dumps(self.to_dict(), **kwargs)

    @classmethod
    def from_dict(cls, data: dict) -> TrialResult:
        """Rebuild a result from ``to_dict`` output."""
        data = {k: v for k, v in data.items() if k not in ("steps", "seconds")}
        data["directions"] = {k: DirectionResult(**v) for k, v in data["directions"].items()}
        data["phases"] = {k: PhaseStats(**v) for k, v in data["phases"].items()}
        if data.get("quality") is not None:
            data["quality"] = Quality(**data["quality"])
        return cls(**data)
