"""Plan files: one searched grasp per (hand, object, grasp type), JSON, validated on load.

The palm pose is stored in the object's frame (so the plan follows the object wherever it
rests); postures are over the hand's independent joints in radians. ``plan_library`` is the
folder ``plans/`` beside a hand's hand.yaml; a file is named ``<object>__<grasp type>.json``.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.errors import GraspSimError, SpecError
from graspsim.sim.planner import GraspPlan
from graspsim.types import GRASP_TYPES

FORMAT_TAG = "graspsim-plan 1"
#: rad a plan's posture may lie outside a joint's limits (rounding of a posture at its limit)
LIMIT_SLACK = 1e-3
GRIPS = ("position", "force")


@dataclass(frozen=True)
class PlanRecord:
    """A plan as stored: palm pose in the object frame plus how it was found and verified."""

    hand: str
    object: str
    grasp_type: str
    preshape: dict[str, float]
    closed: dict[str, float]
    palm_xyz: tuple[float, float, float]  # object frame
    palm_quat: tuple[float, float, float, float]  # object frame, xyzw
    approach: tuple[float, float, float]  # object frame, unit
    standoff: float
    sweep_time: float
    grip: str
    stage1_score: float
    epsilon: float
    touching: tuple[str, ...]
    success: float  # stage-2 success rate
    seeds: int  # stage-2 seeds
    search: dict = field(default_factory=dict)  # seed, budget, timing

    def to_plan(self, object_rest: tuple) -> GraspPlan:
        """The GraspPlan in the world, for the object at ``object_rest`` (xyz, quat)."""
        rot = Rotation.from_quat(object_rest[1])
        xyz = rot.apply(self.palm_xyz) + np.asarray(object_rest[0], float)
        quat = (rot * Rotation.from_quat(self.palm_quat)).as_quat()
        return GraspPlan(dict(self.preshape), dict(self.closed), xyz, quat,
                         rot.apply(self.approach), self.standoff, self.sweep_time, self.grip)

    def to_dict(self) -> dict:
        """JSON-ready form."""
        return {"format": FORMAT_TAG, "hand": self.hand, "object": self.object,
                "grasp_type": self.grasp_type, "preshape": self.preshape,
                "closed": self.closed, "palm_xyz": list(self.palm_xyz),
                "palm_quat": list(self.palm_quat), "approach": list(self.approach),
                "standoff": self.standoff, "sweep_time": self.sweep_time, "grip": self.grip,
                "stage1_score": self.stage1_score, "epsilon": self.epsilon,
                "touching": list(self.touching), "success": self.success, "seeds": self.seeds,
                "search": self.search}


def record_from_plan(plan: GraspPlan, hand: str, obj: str, grasp_type: str,
                     object_rest: tuple, **info) -> PlanRecord:
    """A PlanRecord of a world-frame plan (the object at ``object_rest``)."""
    rot = Rotation.from_quat(object_rest[1])
    xyz = rot.inv().apply(np.asarray(plan.palm_position) - np.asarray(object_rest[0], float))
    quat = (rot.inv() * Rotation.from_quat(plan.palm_orientation)).as_quat()
    return PlanRecord(hand, obj, grasp_type, dict(plan.preshape), dict(plan.closed),
                      tuple(float(v) for v in xyz), tuple(float(v) for v in quat),
                      tuple(float(v) for v in rot.inv().apply(plan.approach)),
                      float(plan.standoff), float(plan.sweep_time), plan.grip, **info)


def save_plan(record: PlanRecord, path: str | os.PathLike, force: bool = False) -> Path:
    """Write a plan file; refuses to overwrite without ``force``."""
    path = Path(path)
    if path.exists() and not force:
        raise GraspSimError(f"{path}: exists (use --force to overwrite)")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")  # whole or absent after a kill
    with open(tmp, "w") as f:
        f.write(json.dumps(record.to_dict(), indent=1, sort_keys=True) + "\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    return path


def _number(path, data, key, lo=-math.inf, hi=math.inf) -> float:
    value = data.get(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SpecError(path, key, f"expected a finite number, got {value!r}")
    if not lo <= value <= hi:
        raise SpecError(path, key, f"expected {lo}..{hi}, got {value}")
    return float(value)


def _vector(path, data, key, n) -> tuple[float, ...]:
    value = data.get(key)
    if not isinstance(value, list) or len(value) != n:
        raise SpecError(path, key, f"expected a list of {n} numbers, got {value!r}")
    out = []
    for i, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise SpecError(path, f"{key}[{i}]", f"expected a finite number, got {v!r}")
        out.append(float(v))
    return tuple(out)


def _posture(path, data, key) -> dict[str, float]:
    value = data.get(key)
    if not isinstance(value, dict) or not value:
        raise SpecError(path, key, "expected a mapping joint name -> radians")
    out = {}
    for k, v in value.items():
        out[str(k)] = _number(path, {f"{key}.{k}": v}, f"{key}.{k}")
    return out


def _text(path, data, key) -> str:
    value = data.get(key)
    if not isinstance(value, str) or not value:
        raise SpecError(path, key, f"expected a non-empty string, got {value!r}")
    return value


def load_plan(path: str | os.PathLike, hand=None) -> PlanRecord:
    """Read and validate a plan file (joint names checked against ``hand`` when given)."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError as exc:
        raise GraspSimError(f"{path}: no such plan file") from exc
    except IsADirectoryError as exc:
        raise GraspSimError(f"{path}: a folder, not a plan file") from exc
    except UnicodeDecodeError as exc:
        raise SpecError(path, f"byte {exc.start}", "not a text (JSON) plan file") from exc
    except json.JSONDecodeError as exc:
        raise SpecError(path, f"line {exc.lineno}", f"not valid JSON ({exc.msg})") from exc
    if not isinstance(data, dict):
        raise SpecError(path, "top level", "expected a JSON object")
    if data.get("format") != FORMAT_TAG:
        raise SpecError(path, "format", f"expected {FORMAT_TAG!r}, got {data.get('format')!r}")
    grasp = _text(path, data, "grasp_type")
    if grasp not in GRASP_TYPES:
        raise SpecError(path, "grasp_type", f"got {grasp!r}, expected one of {GRASP_TYPES}")
    grip = _text(path, data, "grip")
    if grip not in GRIPS:
        raise SpecError(path, "grip", f"got {grip!r}, expected one of {GRIPS}")
    quat = _vector(path, data, "palm_quat", 4)
    if abs(np.linalg.norm(quat) - 1.0) > 1e-3:
        raise SpecError(path, "palm_quat", "expected a unit quaternion (x, y, z, w)")
    approach = _vector(path, data, "approach", 3)
    if abs(np.linalg.norm(approach) - 1.0) > 1e-3:
        raise SpecError(path, "approach", "expected a unit vector")
    touching = data.get("touching", [])
    if not isinstance(touching, list) or not all(isinstance(t, str) for t in touching):
        raise SpecError(path, "touching", "expected a list of finger names")
    search = data.get("search", {})
    if not isinstance(search, dict):
        raise SpecError(path, "search", "expected a mapping")
    record = PlanRecord(
        _text(path, data, "hand"), _text(path, data, "object"), grasp,
        _posture(path, data, "preshape"), _posture(path, data, "closed"),
        _vector(path, data, "palm_xyz", 3), quat, approach,
        _number(path, data, "standoff", 0.0, 1.0), _number(path, data, "sweep_time", 0.0, 10.0),
        grip, _number(path, data, "stage1_score"), _number(path, data, "epsilon", -1.0),
        tuple(touching), _number(path, data, "success", -1.0, 1.0),
        int(_number(path, data, "seeds", 0)), search)
    if hand is not None:
        if record.hand != hand.name:
            raise SpecError(path, "hand", f"plan is for {record.hand!r}, not {hand.name!r}")
        for key in ("preshape", "closed"):
            unknown = sorted(set(getattr(record, key)) - set(hand.independent_joints))
            if unknown:
                raise SpecError(path, f"{key}.{unknown[0]}",
                                f"not an independent joint of {hand.name}")
            for name, value in getattr(record, key).items():
                joint = hand.joint(name)
                if not joint.lower - LIMIT_SLACK <= value <= joint.upper + LIMIT_SLACK:
                    raise SpecError(path, f"{key}.{name}",
                                    f"{value:g} rad is outside the joint's limits "
                                    f"{joint.lower:g}..{joint.upper:g} rad of {hand.name}")
    return record


def plan_library(hand) -> Path:
    """The folder of a hand's shipped plans: ``plans/`` beside its hand.yaml."""
    return Path(hand.source).parent / "plans"


def plan_path(hand, obj_name: str, grasp_type: str) -> Path:
    """Where the library plan of (hand, object, grasp type) lives."""
    return plan_library(hand) / f"{obj_name}__{grasp_type}.json"


def library_plan(hand, obj, grasp_type: str) -> GraspPlan | None:
    """The shipped plan of this (hand, object, type) in the world, or None when there is none."""
    path = plan_path(hand, obj.name, grasp_type)
    if not path.exists():
        return None
    return load_plan(path, hand).to_plan(obj.rest_pose)
