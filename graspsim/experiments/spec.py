"""Experiment specs: a YAML file naming hands, objects, grasp types, seeds and parameter sweeps.

``load_experiment`` validates the file (errors name the file and the field) and ``expand``
turns it into the experiment's trial keys, one per (hand, object, grasp type, seed, parameter
values). The schema::

    name: hands                  # optional, default: the file's stem
    hands: [bh3, sah, human]     # names or folders (relative to the spec file)
    objects: all                 # all | [names or folders] | {grasp_type: [..]} | {by_type: [..]}
    grasp_types: suited          # suited (each object's own grasp_types) | [types]
    seeds: 10                    # a count (0..N-1) or a list of seed indices
    sweep:                       # optional: every combination of the listed values is run
      accel: [4.9, 9.81]         # TrialConfig fields (effort_scale, max_displacement, ...)
      friction_scale: [0.5, 1.0] # multiplies the object's lateral friction
    trial: {hold_time: 0.5}      # optional fixed TrialConfig overrides
    plan: rule                   # rule | library | search | library+search (sim/request.py):
                                 # library: the hand's shipped plans (models/<hand>/plans/)
                                 # where they exist, rules elsewhere; search: every case
                                 # planned once in the results folder's _plans/; library+search:
                                 # shipped plans where they exist, searched elsewhere
    search: {budget: 480}        # optional SearchConfig overrides of the planning
    engine: pybullet             # optional physics engine, or a list run side by side
                                 # ([pybullet, mujoco]; also as sweep: {engine: [...]}); a
                                 # trial's seed is the same in every engine

Parameters (``sweep:`` and ``trial:``), their units and ranges are the table of
``sim/parameters.py``.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

from graspsim.errors import GraspSimError, SpecError
from graspsim.model.fields import read_yaml_mapping
from graspsim.sim.engine import DEFAULT_ENGINE, ENGINES
from graspsim.sim.parameters import PARAMETERS, TRIAL_PARAMETERS, check_values, split_values
from graspsim.sim.trial import TrialConfig
from graspsim.types import GRASP_TYPES

_TOP_KEYS = ("name", "description", "hands", "objects", "grasp_types", "seeds", "sweep",
             "trial", "plan", "search", "engine")
#: Plan sources a spec may name (sim/request.py; ``glove`` needs a glove, files a case each).
PLANS: tuple[str, ...] = ("rule", "library", "search", "library+search")
#: The most seeds a spec may list (a count beyond it is a typo, not an experiment).
MAX_SEEDS = 100_000
#: SearchConfig fields a spec's ``search:`` may set (positive integers).
SEARCH_FIELDS: tuple[str, ...] = ("budget", "population", "top_k", "seeds", "tries")


@dataclass(frozen=True)
class TrialKey:
    """What identifies one trial: hand, object, grasp type, seed index and parameter values."""

    hand: str
    object: str
    grasp_type: str
    seed_index: int
    params: tuple[tuple[str, float], ...] = ()
    engine: str = DEFAULT_ENGINE  # the physics engine (not part of the trial's seed)

    @property
    def id(self) -> str:
        """A canonical string of the key (stable across runs, machines and orderings; the
        engine is named only when it is not the default, so older keys keep their id)."""
        parts = [self.hand, self.object, self.grasp_type, self.seed_index,
                 [[k, float(v)] for k, v in self.params]]
        if self.engine != DEFAULT_ENGINE:
            parts.append(self.engine)
        return json.dumps(parts, separators=(",", ":"))

    def param(self, name: str, default: float | None = None) -> float | None:
        """The value of one swept parameter (``default`` when not swept)."""
        return dict(self.params).get(name, default)


@dataclass(frozen=True)
class ExperimentSpec:
    """A validated experiment: what to run, resolved to hand and object files."""

    name: str
    source: Path
    hands: dict[str, str]  # hand name -> what load_hand is given (a name or a folder)
    objects: dict[str, str]  # object name -> what load_object is given
    grasp_types: tuple[str, ...] | None  # None = each object's suited types
    seeds: tuple[int, ...]
    sweep: dict[str, tuple[float, ...]] = field(default_factory=dict)
    trial: dict[str, float] = field(default_factory=dict)
    plan: str = "rule"
    description: str = ""
    search: dict[str, int] = field(default_factory=dict)  # SearchConfig overrides
    engines: tuple[str, ...] = (DEFAULT_ENGINE,)  # physics engines, each running every key

    @property
    def engine_column(self) -> bool:
        """True when the rows name their engine (any engine but the default alone)."""
        return self.engines != (DEFAULT_ENGINE,)

    def to_dict(self) -> dict:
        """The spec as plain JSON (what its hash covers)."""
        out = {"name": self.name, "hands": dict(self.hands), "objects": dict(self.objects),
               "grasp_types": None if self.grasp_types is None else list(self.grasp_types),
               "seeds": list(self.seeds),
               "sweep": {k: list(v) for k, v in sorted(self.sweep.items())},
               "trial": dict(sorted(self.trial.items())), "plan": self.plan}
        if self.search:
            out["search"] = dict(sorted(self.search.items()))
        if self.engine_column:
            out["engine"] = list(self.engines)
        return out

    def search_config(self):
        """The SearchConfig of the experiment's planning (defaults, then ``search:``)."""
        from graspsim.sim.search import SearchConfig

        return SearchConfig(**self.search)

    @property
    def hash(self) -> str:
        """A short hash of the spec's content (not of its file's formatting)."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def trial_config(self, key: TrialKey) -> TrialConfig:
        """The TrialConfig of one trial: defaults, then ``trial:``, then the key's sweep values."""
        return trial_config(self.trial, key.params)


def trial_values(fixed: dict, params: tuple[tuple[str, float], ...] = ()) -> dict:
    """The parameter values of one trial: ``fixed`` (a spec's ``trial:``), then swept ``params``,
    checked and typed by the table of sim/parameters.py."""
    return check_values({**fixed, **dict(params)})


def trial_config(fixed: dict, params: tuple[tuple[str, float], ...] = ()) -> TrialConfig:
    """TrialConfig defaults replaced by ``fixed`` values, then by swept ``params``."""
    trial, _ = split_values(trial_values(fixed, params))
    return TrialConfig(**trial)


def _names(source: Path, value, where: str, kind: str) -> tuple[str, ...]:
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not value:
        raise SpecError(source, where, f"expected a non-empty list of {kind} names or folders")
    out = []
    for k, item in enumerate(value):
        if not isinstance(item, str) or not item.strip():
            raise SpecError(source, f"{where}[{k}]", f"expected a {kind} name or folder")
        out.append(_local(source, item.strip()))
    return tuple(out)


def _local(source: Path, item: str) -> str:
    """A folder given relative to the spec file becomes absolute; a plain name stays a name."""
    if "/" in item or item.startswith("."):
        return str((source.parent / item).resolve())
    return item


def _load_all(source: Path, items: tuple[str, ...], where: str, loader) -> dict[str, str]:
    """Load each item; returns its name -> how to load it (names must not repeat)."""
    out: dict[str, str] = {}
    for k, item in enumerate(items):
        try:
            name = loader(item).name
        except GraspSimError as exc:
            raise SpecError(source, f"{where}[{k}]", str(exc)) from None
        if name in out:
            raise SpecError(source, f"{where}[{k}]", f"{name!r} is listed twice")
        out[name] = item
    return out


def _objects(source: Path, value) -> dict[str, str]:
    from graspsim.scene import list_objects, load_object

    if value is None or value == "all":
        return {n: n for n in list_objects()}
    if isinstance(value, dict):  # by grasp type: every shipped object suited to these types
        types = value.get("by_type")
        if set(value) != {"by_type"}:
            raise SpecError(source, "objects", "a mapping must be {by_type: [grasp types]}")
        types = _grasp_list(source, types, "objects.by_type")
        names = [n for n in list_objects() if set(load_object(n).grasp_types) & set(types)]
        if not names:
            raise SpecError(source, "objects.by_type", f"no shipped object suits {types}")
        return {n: n for n in names}
    return _load_all(source, _names(source, value, "objects", "object"), "objects", load_object)


def _grasp_list(source: Path, value, where: str) -> tuple[str, ...]:
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not value:
        raise SpecError(source, where, f"expected 'suited' or a list of {', '.join(GRASP_TYPES)}")
    for k, g in enumerate(value):
        if g not in GRASP_TYPES:
            raise SpecError(source, f"{where}[{k}]",
                            f"unknown grasp type {g!r} (known: {', '.join(GRASP_TYPES)})")
    return tuple(dict.fromkeys(value))


def _seeds(source: Path, value) -> tuple[int, ...]:
    if isinstance(value, bool):
        raise SpecError(source, "seeds", "expected a count or a list of seed indices")
    if isinstance(value, int):
        if not 1 <= value <= MAX_SEEDS:
            raise SpecError(source, "seeds", f"expected a count 1..{MAX_SEEDS}, got {value}")
        return tuple(range(value))
    if isinstance(value, list) and value:
        for k, s in enumerate(value):
            if isinstance(s, bool) or not isinstance(s, int) or s < 0:
                raise SpecError(source, f"seeds[{k}]", f"expected an integer >= 0, got {s!r}")
        if len(set(value)) != len(value):
            raise SpecError(source, "seeds", "seed indices repeat")
        return tuple(value)
    raise SpecError(source, "seeds", "expected a count or a non-empty list of seed indices")


def _number(source: Path, value, where: str, name: str) -> float:
    """A parameter value checked against its declared unit and range."""
    try:
        return float(PARAMETERS[name].check(value))
    except GraspSimError as exc:
        raise SpecError(source, where, str(exc).split(": ", 1)[-1]) from None


def _parameters(source: Path, value, where: str, sweep: bool) -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise SpecError(source, where, "expected a mapping parameter -> value")
    allowed = PARAMETERS if sweep else TRIAL_PARAMETERS
    out = {}
    for name, v in value.items():
        if name not in allowed:
            raise SpecError(source, f"{where}.{name}",
                            f"unknown parameter (allowed: {', '.join(allowed)})")
        if sweep:
            values = v if isinstance(v, list) else [v]
            if not values:
                raise SpecError(source, f"{where}.{name}", "expected a non-empty list of values")
            nums = tuple(_number(source, x, f"{where}.{name}[{k}]", name)
                         for k, x in enumerate(values))
            if len(set(nums)) != len(nums):
                raise SpecError(source, f"{where}.{name}", "values repeat")
            out[name] = nums
        else:
            out[name] = _number(source, v, f"{where}.{name}", name)
    return out


def _search(source: Path, value) -> dict[str, int]:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise SpecError(source, "search", "expected a mapping (" + ", ".join(SEARCH_FIELDS) + ")")
    out = {}
    for name, v in value.items():
        if name not in SEARCH_FIELDS:
            raise SpecError(source, f"search.{name}",
                            f"unknown field (allowed: {', '.join(SEARCH_FIELDS)})")
        if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= 100_000:
            raise SpecError(source, f"search.{name}", f"expected an integer 1..100000, got {v!r}")
        out[name] = v
    return out


def _engines(source: Path, data: dict, swept) -> tuple[str, ...]:
    """The spec's engines: ``engine:`` (a name or a list) or ``sweep: {engine: [...]}``
    (taken out of ``swept``, the numeric sweep)."""
    where, value = "engine", data.get("engine", DEFAULT_ENGINE)
    if isinstance(swept, dict) and "engine" in swept:
        if "engine" in data:
            raise SpecError(source, "sweep.engine", "also given as engine:; give it once")
        where, value = "sweep.engine", swept.pop("engine")
    names = [value] if isinstance(value, str) else value
    if not isinstance(names, list) or not names:
        raise SpecError(source, where, "expected an engine name or a list of them "
                                       f"({', '.join(ENGINES)})")
    for name in names:
        if name not in ENGINES:
            raise SpecError(source, where, f"unknown physics engine {name!r} (known: "
                                           f"{', '.join(ENGINES)})")
    if len(set(names)) != len(names):
        raise SpecError(source, where, "an engine is listed twice")
    return tuple(names)


def parse_experiment(data: dict, source: Path) -> ExperimentSpec:
    """Validate an experiment mapping read from ``source``."""
    from graspsim.hands import load_hand

    unknown = sorted(set(data) - set(_TOP_KEYS))
    if unknown:
        raise SpecError(source, unknown[0], f"unknown field (allowed: {', '.join(_TOP_KEYS)})")
    name = data.get("name", source.stem)
    if not isinstance(name, str) or not name:
        raise SpecError(source, "name", "expected a non-empty string")
    if "hands" not in data:
        raise SpecError(source, "hands", "missing (a list of hand names or folders)")
    hands = _load_all(source, _names(source, data["hands"], "hands", "hand"), "hands", load_hand)
    objects = _objects(source, data.get("objects", "all"))
    gt = data.get("grasp_types", "suited")
    grasp_types = None if gt == "suited" else _grasp_list(source, gt, "grasp_types")
    if "seeds" not in data:
        raise SpecError(source, "seeds", "missing (a count or a list of seed indices)")
    seeds = _seeds(source, data["seeds"])
    swept = dict(data.get("sweep") or {}) if isinstance(data.get("sweep"), dict) else \
        data.get("sweep")
    engines = _engines(source, data, swept)
    sweep = _parameters(source, swept, "sweep", sweep=True)
    trial = _parameters(source, data.get("trial"), "trial", sweep=False)
    both = sorted(set(sweep) & set(trial))
    if both:
        raise SpecError(source, f"trial.{both[0]}", "also swept; give it in one place only")
    plan = data.get("plan", "rule")
    if plan == "default":
        raise SpecError(source, "plan", "'default' is now called 'rule' (the rule-based plans)")
    if plan not in PLANS:
        raise SpecError(source, "plan", f"unknown plan source {plan!r} (known: "
                                        f"{', '.join(PLANS)})")
    search = _search(source, data.get("search"))
    description = data.get("description", "")
    if not isinstance(description, str):
        raise SpecError(source, "description", "expected a string")
    spec = ExperimentSpec(name, source, hands, objects, grasp_types, seeds, sweep, trial, plan,
                          description, search, engines)
    try:
        spec.trial_config(TrialKey("", "", "", 0, tuple((k, v[0]) for k, v in sweep.items())))
    except (TypeError, ValueError) as exc:
        raise SpecError(source, "trial", str(exc)) from None
    return spec


def load_experiment(path: str | os.PathLike) -> ExperimentSpec:
    """Read and validate an experiment YAML file (or a shipped one by name, e.g. ``hands``)."""
    from graspsim.assets import experiment_file

    source = experiment_file(path)
    return parse_experiment(read_yaml_mapping(source, "experiment"), source)


def trial_count(spec: ExperimentSpec) -> int:
    """How many trials the spec holds, without listing them."""
    from graspsim.scene import load_object

    combos = 1
    for values in spec.sweep.values():
        combos *= len(values)
    types = sum(len(spec.grasp_types or load_object(spec.objects[o]).grasp_types)
                for o in spec.objects)
    return len(spec.hands) * types * combos * len(spec.seeds) * len(spec.engines)


def expand(spec: ExperimentSpec) -> list[TrialKey]:
    """Every trial key of the experiment, in a canonical order."""
    from graspsim.scene import load_object

    names = sorted(spec.sweep)
    combos = [tuple(zip(names, values, strict=True))
              for values in itertools.product(*(spec.sweep[n] for n in names))]
    keys = []
    for hand in spec.hands:
        for obj in spec.objects:
            types = spec.grasp_types or load_object(spec.objects[obj]).grasp_types
            for grasp_type in types:
                for params in combos:
                    for engine in spec.engines:
                        for seed in spec.seeds:
                            keys.append(TrialKey(hand, obj, grasp_type, seed, params, engine))
    return keys
