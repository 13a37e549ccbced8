"""Design specs: a base hand, the hand.yaml numbers to vary, constraints, objective, optimiser.

``load_design`` validates the YAML file; every error names the file and the key. The schema::

    name: bh3_links               # optional, default: the file's stem
    base: bh3                     # a shipped hand's name or a folder (relative to this file)
    parameters:                   # each: path or paths into hand.yaml, and a range
      finger_length:              # values in hand.yaml's own units (degrees when units: deg)
        paths: [fingers[index].joints[index.distal].origin.xyz[2], ...]
        range: [0.8, 1.3]
        scale: true               # the value multiplies each path's base value (default false)
      motors: {synergies: true, range: [2, 4]}   # M PMD synergy motors (hands build --synergies)
    constraints:
      pose: open                  # no self-collision at this pose (default open; null: none)
      max_span: 0.30              # m: largest extent of the hand at that pose
      max_mass: 1.5               # kg
    objective:                    # planned-grasp success over objects x grasp types x seeds
      objects: [can_66, box_70]   # named objects, and/or (after them) a generated draw:
      household: {count: 8, seed: 5, kinds: [can, box]}   # disjoint from heldout's draw
      grasp_types: suited         # or a list
      seeds: 2
      search: {budget: 96}        # the planner's SearchConfig overrides (experiment spec's)
      trial: {}                   # fixed trial parameters (experiment spec's trial:)
      penalties: {motors: 0.0, dof: 0.0, mass: 0.0}   # per actuator / joint / kg
    heldout:                      # scores the finalists (and the base) only
      objects: [...]              # or household: {count: 3, seed: 7, kinds: [can, box]}
      seeds: 2
      finalists: 2
    optimiser:
      sampler: tpe                # tpe | cmaes | random
      seed: 0
      designs: 10                 # the budget (graspsim design run --budget overrides it)
      prune_after: 1              # objects evaluated before a design may be pruned (0: never)
      startup: 4                  # designs before pruning starts
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

from graspsim.errors import GraspSimError, SpecError
from graspsim.model.fields import read_yaml_mapping

_TOP = ("name", "description", "base", "parameters", "constraints", "objective", "heldout",
        "optimiser")
_PARAM = ("path", "paths", "range", "scale", "synergies", "log")
_CONSTRAINTS = ("pose", "max_span", "max_mass")
_OBJECTIVE = ("objects", "household", "grasp_types", "seeds", "search", "trial", "penalties",
              "plan")
_PENALTIES = ("motors", "dof", "mass")
_HELDOUT = ("objects", "household", "seeds", "finalists", "grasp_types")
_HOUSEHOLD = ("count", "seed", "kinds")
_OPTIMISER = ("sampler", "seed", "designs", "prune_after", "startup")
#: Samplers a spec may name (Optuna's TPE, CMA-ES through the cmaes package, uniform random).
SAMPLERS: tuple[str, ...] = ("tpe", "cmaes", "random")
#: Fields of ``to_dict`` that only the held-out scoring of the finalists depends on.
HELDOUT_KEYS = ("heldout_objects", "household", "heldout_seeds", "heldout_grasp_types",
                "finalists")
#: Most designs a spec may ask for (a larger count is a typo).
MAX_DESIGNS = 10_000


@dataclass(frozen=True)
class Parameter:
    """One design parameter: its range and the hand.yaml numbers it sets (or the motors)."""

    name: str
    low: float
    high: float
    paths: tuple[str, ...] = ()
    scale: bool = False  # the value multiplies each path's base value
    synergies: bool = False  # the value is the number of PMD synergy motors (integer)
    log: bool = False

    @property
    def integer(self) -> bool:
        """Whether the parameter takes integer values."""
        return self.synergies

    def to_dict(self) -> dict:
        """Plain JSON."""
        return {"name": self.name, "range": [self.low, self.high], "paths": list(self.paths),
                "scale": self.scale, "synergies": self.synergies, "log": self.log}


@dataclass(frozen=True)
class DesignSpec:
    """A validated design study."""

    name: str
    source: Path
    base: str  # what load_hand is given
    parameters: tuple[Parameter, ...]
    objects: tuple[str, ...]  # the named training objects (the generated ones follow them)
    seeds: int
    grasp_types: tuple[str, ...] | None = None  # None: each object's suited types
    search: dict = field(default_factory=dict)
    trial: dict = field(default_factory=dict)
    penalties: dict = field(default_factory=dict)
    pose: str | None = "open"
    max_span: float | None = None
    max_mass: float | None = None
    heldout_objects: tuple[str, ...] = ()
    household: dict | None = None
    heldout_seeds: int = 2
    heldout_grasp_types: tuple[str, ...] | None = None
    finalists: int = 2
    sampler: str = "tpe"
    seed: int = 0
    designs: int = 10
    prune_after: int = 1
    startup: int = 4
    description: str = ""
    training_household: dict | None = None  # a generated training draw {count, seed, kinds}

    def to_dict(self) -> dict:
        """The spec as plain JSON (what its hash covers)."""
        data = {"name": self.name, "base": self.base,
                "parameters": [p.to_dict() for p in self.parameters],
                "objects": list(self.objects), "seeds": self.seeds,
                "grasp_types": None if self.grasp_types is None else list(self.grasp_types),
                "search": dict(sorted(self.search.items())),
                "trial": dict(sorted(self.trial.items())),
                "penalties": dict(sorted(self.penalties.items())), "pose": self.pose,
                "max_span": self.max_span, "max_mass": self.max_mass,
                "heldout_objects": list(self.heldout_objects), "household": self.household,
                "heldout_seeds": self.heldout_seeds,
                "heldout_grasp_types": (None if self.heldout_grasp_types is None
                                        else list(self.heldout_grasp_types)),
                "finalists": self.finalists, "sampler": self.sampler, "seed": self.seed,
                "prune_after": self.prune_after, "startup": self.startup}
        if self.training_household is not None:  # without one, the hash is what it was before
            data["training_household"] = self.training_household
        return data

    @property
    def hash(self) -> str:
        """A short hash of what decides the study's designs and training scores (not the
        budget, not the held-out scoring: a study can grow, its finalists be re-scored)."""
        data = {k: v for k, v in self.to_dict().items() if k not in HELDOUT_KEYS}
        text = json.dumps(data, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def heldout_key(self) -> str:
        """A short hash of the held-out scoring settings (objects, seeds, grasp types)."""
        data = {k: v for k, v in self.to_dict().items() if k in HELDOUT_KEYS}
        text = json.dumps(data, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:12]

    def parameter(self, name: str) -> Parameter:
        """The parameter of that name."""
        return next(p for p in self.parameters if p.name == name)


def _mapping(source: Path, value, where: str, allowed: tuple[str, ...]) -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise SpecError(source, where, f"expected a mapping ({', '.join(allowed)})")
    for key in value:
        if key not in allowed:
            raise SpecError(source, f"{where}.{key}" if where else str(key),
                            f"unknown field (allowed: {', '.join(allowed)})")
    return value


def _number(source: Path, value, where: str, low: float | None = None,
            positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SpecError(source, where, f"expected a number, got {value!r}")
    value = float(value)
    if value != value or value in (float("inf"), float("-inf")):
        raise SpecError(source, where, "expected a finite number")
    if positive and value <= 0:
        raise SpecError(source, where, f"expected a number > 0, got {value:g}")
    if low is not None and value < low:
        raise SpecError(source, where, f"expected a number >= {low:g}, got {value:g}")
    return value


def _int(source: Path, value, where: str, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise SpecError(source, where, f"expected an integer {low}..{high}, got {value!r}")
    return value


def _base(source: Path, value) -> str:
    from graspsim.hands import load_hand

    if not isinstance(value, str) or not value.strip():
        raise SpecError(source, "base", "expected a hand name or folder")
    item = value.strip()
    if "/" in item or item.startswith("."):
        item = str((source.parent / item).resolve())
    try:
        load_hand(item, write_urdf=False)
    except GraspSimError as exc:
        raise SpecError(source, "base", str(exc)) from None
    return item


def _parameter(source: Path, name: str, value, base_data: dict) -> Parameter:
    from graspsim.design.paths import PathError, get_number

    where = f"parameters.{name}"
    value = _mapping(source, value, where, _PARAM)
    rng = value.get("range")
    if not isinstance(rng, list) or len(rng) != 2:
        raise SpecError(source, f"{where}.range", "expected [low, high]")
    low = _number(source, rng[0], f"{where}.range[0]")
    high = _number(source, rng[1], f"{where}.range[1]")
    if not low < high:
        raise SpecError(source, f"{where}.range", f"expected low < high, got [{low:g}, {high:g}]")
    flags = {}
    for flag in ("scale", "synergies", "log"):
        flags[flag] = value.get(flag, False)
        if not isinstance(flags[flag], bool):
            raise SpecError(source, f"{where}.{flag}", "expected true or false")
    if flags["log"] and low <= 0:
        raise SpecError(source, f"{where}.range", "a log parameter needs low > 0")
    if flags["synergies"]:
        if "path" in value or "paths" in value or flags["scale"]:
            raise SpecError(source, where, "a synergies parameter takes no path and no scale")
        if low != int(low) or high != int(high) or low < 1:
            raise SpecError(source, f"{where}.range", "expected whole motor counts >= 1")
        return Parameter(name, float(int(low)), float(int(high)), synergies=True,
                         log=flags["log"])
    if ("path" in value) == ("paths" in value):
        raise SpecError(source, where, "give path (one) or paths (a list), not both or none")
    paths = value.get("paths", [value.get("path")])
    if not isinstance(paths, list) or not paths:
        raise SpecError(source, f"{where}.paths", "expected a non-empty list of paths")
    for k, path in enumerate(paths):
        at = f"{where}.path" if "path" in value else f"{where}.paths[{k}]"
        try:
            get_number(base_data, path)
        except PathError as exc:
            raise SpecError(source, at, f"{exc} in the base hand.yaml") from None
    if len(set(paths)) != len(paths):
        raise SpecError(source, f"{where}.paths", "paths repeat")
    return Parameter(name, low, high, tuple(paths), flags["scale"], False, flags["log"])


def _objects(source: Path, value, where: str) -> tuple[str, ...]:
    from graspsim.scene import load_object

    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not value:
        raise SpecError(source, where, "expected a non-empty list of object names or folders")
    out = []
    for k, item in enumerate(value):
        if not isinstance(item, str) or not item.strip():
            raise SpecError(source, f"{where}[{k}]", "expected an object name or folder")
        item = item.strip()
        if "/" in item or item.startswith("."):
            item = str((source.parent / item).resolve())
        try:
            load_object(item)
        except GraspSimError as exc:
            raise SpecError(source, f"{where}[{k}]", str(exc)) from None
        out.append(item)
    if len(set(out)) != len(out):
        raise SpecError(source, where, "objects repeat")
    return tuple(out)


def _grasp_types(source: Path, value, where: str) -> tuple[str, ...] | None:
    from graspsim.types import GRASP_TYPES

    if value is None or value == "suited":
        return None
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not value:
        raise SpecError(source, where, "expected 'suited' or a list of grasp types")
    for k, g in enumerate(value):
        if g not in GRASP_TYPES:
            raise SpecError(source, f"{where}[{k}]",
                            f"unknown grasp type {g!r} (known: {', '.join(GRASP_TYPES)})")
    return tuple(dict.fromkeys(value))


def _objective(source: Path, data: dict) -> dict:
    from graspsim.experiments.spec import _parameters, _search

    obj = _mapping(source, data.get("objective"), "objective", _OBJECTIVE)
    if "objects" not in obj and "household" not in obj:
        raise SpecError(source, "objective.objects", "missing (the training objects, or a "
                                                     "generated draw: objective.household)")
    if obj.get("plan", "search") != "search":
        raise SpecError(source, "objective.plan", "designs are judged by planned grasps: "
                                                  "only 'search' is allowed")
    penalties = _mapping(source, obj.get("penalties"), "objective.penalties", _PENALTIES)
    try:
        search = _search(source, obj.get("search"))
        trial = _parameters(source, obj.get("trial"), "trial", sweep=False)
    except SpecError as exc:
        raise SpecError(source, f"objective.{exc.field}", str(exc).split(": ", 2)[-1]) from None
    return {"objects": (_objects(source, obj["objects"], "objective.objects")
                        if "objects" in obj else ()),
            "training_household": (_household(source, obj["household"], "objective.household")
                                   if "household" in obj else None),
            "grasp_types": _grasp_types(source, obj.get("grasp_types"), "objective.grasp_types"),
            "seeds": _int(source, obj.get("seeds", 2), "objective.seeds", 1, 1000),
            "search": search, "trial": trial,
            "penalties": {k: _number(source, v, f"objective.penalties.{k}", low=0.0)
                          for k, v in penalties.items()}}


def _heldout(source: Path, data: dict) -> dict:
    held = _mapping(source, data.get("heldout"), "heldout", _HELDOUT)
    out = {"heldout_seeds": _int(source, held.get("seeds", 2), "heldout.seeds", 1, 1000),
           "finalists": _int(source, held.get("finalists", 2), "heldout.finalists", 1, 100),
           "heldout_grasp_types": _grasp_types(source, held.get("grasp_types"),
                                               "heldout.grasp_types")}
    if "objects" in held and "household" in held:
        raise SpecError(source, "heldout", "give objects or household, not both")
    if "objects" in held:
        out["heldout_objects"] = _objects(source, held["objects"], "heldout.objects")
    if "household" in held:
        out["household"] = _household(source, held["household"], "heldout.household")
    return out


def _household(source: Path, value, where: str) -> dict:
    from graspsim.scene.household import KINDS

    hh = _mapping(source, value, where, _HOUSEHOLD)
    kinds = hh.get("kinds", list(KINDS))
    if not isinstance(kinds, list) or not kinds:
        raise SpecError(source, f"{where}.kinds", "expected a list of kinds")
    for k, kind in enumerate(kinds):
        if kind not in KINDS:
            raise SpecError(source, f"{where}.kinds[{k}]",
                            f"unknown kind {kind!r} (known: {', '.join(KINDS)})")
    return {"count": _int(source, hh.get("count", len(kinds)), f"{where}.count", 1, 500),
            "seed": _int(source, hh.get("seed", 0), f"{where}.seed", 0, 2**31),
            "kinds": list(kinds)}


def _disjoint(source: Path, spec: DesignSpec) -> None:
    """Refuse a study whose training objects include a held-out one."""
    from graspsim.design.draws import shared_objects

    named = sorted(set(spec.objects) & set(spec.heldout_objects))
    if named:
        raise SpecError(source, "heldout.objects", f"{', '.join(named)} also in "
                        "objective.objects: training would see the held-out objects")
    shared = shared_objects(spec.training_household, spec.household)
    if shared:
        pairs = ", ".join(f"{a} = {b}" for a, b in shared[:3])
        raise SpecError(source, "objective.household",
                        f"{len(shared)} of its objects are held-out ones ({pairs}): draw the "
                        "training set with another seed than heldout.household")


def _optimiser(source: Path, data: dict) -> dict:
    opt = _mapping(source, data.get("optimiser"), "optimiser", _OPTIMISER)
    sampler = opt.get("sampler", "tpe")
    if sampler not in SAMPLERS:
        raise SpecError(source, "optimiser.sampler",
                        f"unknown sampler {sampler!r} (known: {', '.join(SAMPLERS)})")
    return {"sampler": sampler,
            "seed": _int(source, opt.get("seed", 0), "optimiser.seed", 0, 2**31),
            "designs": _int(source, opt.get("designs", 10), "optimiser.designs", 1, MAX_DESIGNS),
            "prune_after": _int(source, opt.get("prune_after", 1), "optimiser.prune_after", 0,
                                1000),
            "startup": _int(source, opt.get("startup", 4), "optimiser.startup", 0, MAX_DESIGNS)}


def parse_design(data: dict, source: Path) -> DesignSpec:
    """Validate a design mapping read from ``source``."""
    from graspsim.hands import load_hand

    _mapping(source, data, "", _TOP)
    name = data.get("name", source.stem)
    if not isinstance(name, str) or not name.strip():
        raise SpecError(source, "name", "expected a non-empty string")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise SpecError(source, "description", "expected a string")
    if "base" not in data:
        raise SpecError(source, "base", "missing (the hand the designs start from)")
    base = _base(source, data["base"])
    base_data = read_yaml_mapping(load_hand(base, write_urdf=False).source, "hand")
    params = _mapping(source, data.get("parameters"), "parameters", tuple(data.get("parameters")
                                                                          or ()))
    if not params:
        raise SpecError(source, "parameters", "missing (at least one parameter to vary)")
    parameters = tuple(_parameter(source, str(n), v, base_data) for n, v in params.items())
    if sum(p.synergies for p in parameters) > 1:
        raise SpecError(source, "parameters", "at most one synergies parameter")
    cons = _mapping(source, data.get("constraints"), "constraints", _CONSTRAINTS)
    pose = cons.get("pose", "open")
    if pose is not None:
        poses = base_data.get("poses") or {}
        if pose not in poses and pose != "zero":
            raise SpecError(source, "constraints.pose", f"the base hand has no pose {pose!r} "
                            f"(poses: {', '.join(['zero', *poses])})")
    limits = {k: (None if cons.get(k) is None else
                  _number(source, cons[k], f"constraints.{k}", positive=True))
              for k in ("max_span", "max_mass")}
    spec = DesignSpec(name=name.strip(), source=source, base=base, parameters=parameters,
                      pose=pose, description=description, **limits, **_objective(source, data),
                      **_heldout(source, data), **_optimiser(source, data))
    _disjoint(source, spec)
    return spec


def load_design(path: str | os.PathLike) -> DesignSpec:
    """Read and validate a design YAML file (or a shipped one by name, e.g. ``bh3_links``)."""
    from graspsim.assets import design_file

    source = design_file(path)
    return parse_design(read_yaml_mapping(source, "design spec"), source)
