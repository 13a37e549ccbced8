"""One design judged: written as a hand folder, checked, held to its constraints, scored.

The score is the training success rate minus the spec's penalties (``motors``: per actuator,
i.e. per synergy motor or, without synergies, per independently driven joint; ``dof``: per
independent joint of the mechanism; ``mass``: per kg); a design that breaks a constraint is
not run and scores REJECTED.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from graspsim.design.build import check_design, write_design
from graspsim.design.constraints import violations
from graspsim.design.objective import Engine, Tally, score_hand
from graspsim.design.objectsets import training_objects
from graspsim.design.spec import DesignSpec
from graspsim.errors import GraspSimError

#: The score of a design that breaks a constraint (below any success rate minus penalties
#: a spec would sensibly set).
REJECTED = -1.0


@dataclass
class Outcome:
    """What one design did: its size, its tally, its score, and whether it stopped early."""

    design: str
    values: dict[str, float]
    dof: int = 0  # actuated DOF: synergy motors, or independent joints without synergies
    motors: int = 0  # synergy motors (0: every joint driven on its own)
    mass: float = 0.0
    rejected: str = ""  # why, when a constraint is broken
    pruned: bool = False
    objects_run: int = 0
    tally: Tally = field(default_factory=Tally)
    score: float = REJECTED
    joints: int = 0  # independent joints of the mechanism

    def to_dict(self) -> dict:
        """Plain JSON (one line of the study's history)."""
        return {"design": self.design, "values": dict(self.values), "dof": self.dof,
                "motors": self.motors, "mass": self.mass, "rejected": self.rejected,
                "pruned": self.pruned, "objects_run": self.objects_run,
                "success": self.tally.rate, "tally": self.tally.to_dict(), "score": self.score,
                "joints": self.joints}

    @classmethod
    def from_dict(cls, data: dict) -> Outcome:
        """The inverse of :meth:`to_dict`."""
        return cls(data["design"], dict(data["values"]), data["dof"], data["motors"],
                   data["mass"], data["rejected"], data["pruned"], data["objects_run"],
                   Tally.from_dict(data["tally"]), data["score"], data.get("joints", 0))


def penalty(spec: DesignSpec, out: Outcome) -> float:
    """The spec's penalty of a design of this size (actuators, joints, mass)."""
    p = spec.penalties
    return (p.get("motors", 0.0) * out.dof + p.get("dof", 0.0) * out.joints
            + p.get("mass", 0.0) * out.mass)


def describe(spec: DesignSpec, hand_folder: str | Path, name: str,
             values: dict[str, float]) -> Outcome:
    """Check a written hand folder (``hands check``) and its constraints."""
    report = check_design(hand_folder)
    out = Outcome(name, dict(values), int(report["dof"]), len(report["motors"]),
                  float(report["spec_mass"]), joints=int(report["independent_joints"]))
    from graspsim.hands import load_hand

    broken = violations(spec, load_hand(hand_folder), out.mass)
    out.rejected = "; ".join(broken)
    return out


def evaluate_design(spec: DesignSpec, values: dict[str, float], name: str, root: str | Path,
                    engine: Engine,
                    after_object: Callable[[int, float], bool] | None = None) -> Outcome:
    """Write, check and score the design ``values`` as ``root/hands/NAME``; its experiments
    go into ``root/trials/NAME/``. ``after_object(k, score_so_far)`` may stop it (pruned)."""
    root = Path(root)
    folder = root / "hands" / name
    try:
        write_design(spec, values, folder)
        out = describe(spec, folder, name, values)
    except GraspSimError as exc:  # the loader refuses it (a grasp posture outside a new limit)
        return Outcome(name, dict(values), rejected=f"invalid hand: {exc}")
    if out.rejected:
        return out
    cost = penalty(spec, out)

    def step(k: int, tally: Tally) -> bool:
        return after_object is None or after_object(k, tally.rate - cost)

    objects = training_objects(spec, root)
    out.tally, out.objects_run = score_hand(spec, folder, objects, spec.seeds,
                                            spec.grasp_types, root / "trials" / name, engine,
                                            step)
    out.pruned = out.objects_run < len(objects)
    out.score = out.tally.rate - cost
    return out


def evaluate_base(spec: DesignSpec, root: str | Path, engine: Engine) -> Outcome:
    """The base hand scored as the designs are (``root/trials/base/``)."""
    from graspsim.hands import load_hand

    base = load_hand(spec.base)
    out = describe(spec, base.source.parent, "base", {})
    out.rejected = ""  # the reference is scored whatever its constraints say
    cost = penalty(spec, out)
    out.tally, out.objects_run = score_hand(spec, base.source.parent,
                                            training_objects(spec, root), spec.seeds,
                                            spec.grasp_types, root / "trials" / "base", engine)
    out.score = out.tally.rate - cost
    return out
