"""One trial, one door: a frozen :class:`TrialRequest` and :func:`run_request`, which runs it.

Every trial graspsim runs — from a glove session, an experiment, a report's re-run,
``graspsim trial``, the planner's stage 2 and the bench scripts — is a request: hand,
object, grasp type, seed, the plan source, optional glove postures, the trial config and the
world overrides. :func:`choose_plan` is the one place that turns a plan source into a plan:

``rule``            the rule plan of ``sim/planner.py`` (with the request's postures if given)
``library``         the hand's shipped plan of (object, type) when there is one, else ``rule``
``search``          the two-stage search of ``sim/search.py`` (seeded by the case's key)
``library+search``  the shipped plan when there is one, else ``search``
``glove``           a short search around the request's (glove-mapped) postures
a plan file path    that file (it must be for this hand, object and grasp type)

A :class:`~graspsim.sim.planner.GraspPlan` may stand in for the source (the planner's stage 2
verifying its own candidates). Searched plans are kept by a :class:`PlanBook`, in memory or in
a folder of plan files (an experiment's ``_plans/``).
"""

from __future__ import annotations

import hashlib
import json
import shlex
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

from graspsim.errors import GraspSimError, SpecError, UnknownNameError
from graspsim.seeds import key_seed
from graspsim.sim.engine import DEFAULT_ENGINE, check_engine
from graspsim.sim.parameters import PARAMETERS, check_values, split_values
from graspsim.sim.planner import GraspPlan
from graspsim.sim.results import TrialResult
from graspsim.sim.trial import TrialConfig, run_trial
from graspsim.types import GRASP_TYPES

#: Plan sources by name (a plan file's path is the other kind of source).
PLAN_SOURCES: tuple[str, ...] = ("rule", "library", "search", "library+search", "glove")
#: Sources that may search (and so may take seconds to a minute per new case).
SEARCHING: tuple[str, ...] = ("search", "library+search", "glove")

Posture = tuple[tuple[str, float], ...]


def _posture(value: Mapping[str, float] | Posture | None) -> Posture | None:
    if value is None:
        return None
    items = value.items() if isinstance(value, Mapping) else value
    return tuple(sorted((str(k), float(v)) for k, v in items))


def is_plan_file(source: str) -> bool:
    """Whether a plan source names a file rather than one of PLAN_SOURCES."""
    return source not in PLAN_SOURCES


def check_plan_source(source: str, where: str = "plan") -> str:
    """``source`` when it is a named source or an existing plan file, else a one-line error."""
    if not isinstance(source, str) or not source:
        raise GraspSimError(f"{where}: expected one of {', '.join(PLAN_SOURCES)} or a plan file, "
                            f"got {source!r}")
    if source in PLAN_SOURCES:
        return source
    path = Path(source)
    if path.suffix != ".json" and not path.exists():
        raise GraspSimError(f"{where}: {source!r} is neither a plan source "
                            f"({', '.join(PLAN_SOURCES)}) nor a plan file")
    if not path.is_file():
        raise GraspSimError(f"{where}: {source}: no such plan file")
    return source


@dataclass(frozen=True)
class WorldOverrides:
    """What a trial changes in its world (``world`` parameters of sim/parameters.py)."""

    friction_scale: float = 1.0

    def __post_init__(self) -> None:
        for f in fields(self):
            PARAMETERS[f.name].check(getattr(self, f.name), "world")

    @contextmanager
    def applied(self, world) -> Iterator[None]:
        """The world with these overrides for the duration of the block."""
        obj = world.object
        if self.friction_scale == 1.0:
            yield
            return
        lateral, spinning, rolling = obj.friction
        world.set_object_friction((lateral * self.friction_scale, spinning, rolling))
        try:
            yield
        finally:
            world.set_object_friction(obj.friction)


@dataclass(frozen=True)
class TrialRequest:
    """Everything that decides one trial; a stored row rebuilds it exactly."""

    hand: str  # a hand name or folder: what load_hand is given
    object: str  # an object name or folder: what load_object is given
    grasp_type: str
    seed: int
    plan: str | GraspPlan = "library"  # a PLAN_SOURCES name, a plan file, or a plan itself
    preshape: Posture | None = None  # glove-mapped postures over independent joints (rad)
    closed: Posture | None = None
    config: TrialConfig = field(default_factory=TrialConfig)
    world: WorldOverrides = field(default_factory=WorldOverrides)
    #: the search of ``search``/``glove`` sources (None: SearchConfig() / glove_search())
    search: object | None = None
    search_seed: int | None = None  # None: derived from (hand, object, grasp type)
    engine: str = DEFAULT_ENGINE  # the physics engine (sim/engine.py ENGINES)

    def __post_init__(self) -> None:
        if self.grasp_type not in GRASP_TYPES:
            raise UnknownNameError("grasp type", self.grasp_type, GRASP_TYPES)
        check_engine(self.engine)
        object.__setattr__(self, "preshape", _posture(self.preshape))
        object.__setattr__(self, "closed", _posture(self.closed))
        if self.plan == "glove" and self.preshape is None:
            raise GraspSimError("plan source glove needs the glove's pre-shape posture")

    @classmethod
    def with_values(cls, hand: str, obj: str, grasp_type: str, seed: int,
                    values: Mapping[str, float] | None = None, **kwargs) -> TrialRequest:
        """A request whose trial and world parameters come from one checked mapping."""
        trial, world = split_values(check_values(dict(values or {})))
        config = replace(kwargs.pop("config", None) or TrialConfig(), **trial)
        return cls(hand, obj, grasp_type, seed, config=config,
                   world=WorldOverrides(**world), **kwargs)

    @property
    def values(self) -> dict[str, float]:
        """The parameters this request sets away from their defaults (name -> value)."""
        out = {}
        default, world0 = TrialConfig(), WorldOverrides()
        for name, p in PARAMETERS.items():
            source, base = (self.config, default) if p.target == "trial" else (self.world, world0)
            if getattr(source, name) != getattr(base, name):
                out[name] = getattr(source, name)
        return out

    def replay_command(self) -> str:
        """The one ``graspsim trial`` command that runs this request again."""
        if isinstance(self.plan, GraspPlan):
            raise GraspSimError("a request with an in-memory plan has no replay command")
        if self.preshape is not None:
            raise GraspSimError("a request with glove postures has no replay command "
                                "(its rerun recording holds the postures)")
        words = ["graspsim", "trial", "--hand", self.hand, "--object", self.object,
                 "--grasp", self.grasp_type, "--seed", str(self.seed), "--plan", self.plan]
        if self.engine != DEFAULT_ENGINE:
            words += ["--engine", self.engine]
        for name, value in self.values.items():
            words += ["--set", f"{name}={value!r}"]
        return " ".join(shlex.quote(w) for w in words)


def case_seed(hand: str, obj: str, grasp_type: str) -> int:
    """The search seed of a case: derived from (hand, object, grasp type) names alone."""
    return key_seed("plan", hand, obj, grasp_type) % (2 ** 31)


def glove_search(budget: int = 96):
    """The search of the ``glove`` source: small enough to keep up with a live session."""
    from graspsim.sim.search import SearchConfig

    return SearchConfig(budget=budget, population=32, top_k=2, seeds=1, stage2_rounds=1,
                        tries=1)


@dataclass(frozen=True)
class ResolvedPlan:
    """The plan a request runs, where it came from and its id."""

    plan: GraspPlan
    source: str  # rule, library, search, glove, file or given
    plan_id: str
    path: str = ""  # the plan file, for library and file sources (and searched plans on disk)
    info: dict = field(default_factory=dict, compare=False)  # how a searched plan was found


def plan_id(plan: GraspPlan) -> str:
    """A short content hash of a plan (postures, palm pose, approach, grip)."""
    data = {"preshape": {k: round(v, 9) for k, v in sorted(plan.preshape.items())},
            "closed": {k: round(v, 9) for k, v in sorted(plan.closed.items())},
            "palm": [round(float(v), 9) for v in (*plan.palm_position, *plan.palm_orientation)],
            "approach": [round(float(v), 9) for v in plan.approach],
            "standoff": round(plan.standoff, 9), "sweep": round(plan.sweep_time, 9),
            "grip": plan.grip}
    text = json.dumps(data, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def file_id(path: str | Path) -> str:
    """A short content hash of a plan file."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:12]


class PlanBook:
    """Searched plans by case: in memory, and in ``folder`` as plan files when given.

    ``search=False`` makes a missing searched plan an error instead of a search (an
    experiment's trials use the plans its planning phase wrote).
    """

    def __init__(self, folder: str | Path | None = None, search: bool = True):
        self.folder = Path(folder) if folder is not None else None
        self.allow_search = search
        self._memory: dict[tuple, ResolvedPlan] = {}

    def path(self, hand, obj, grasp_type: str) -> Path | None:
        """Where the searched plan of a case is kept (None: in memory only)."""
        if self.folder is None:
            return None
        return self.folder / f"{hand.name}__{obj.name}__{grasp_type}.json"

    def searched(self, world, request: TrialRequest, source: str,
                 trial: Callable[[GraspPlan, int], TrialResult]) -> ResolvedPlan:
        """The case's searched plan: the kept one, else a new search (kept afterwards)."""
        hand, obj = world.hand, world.object
        cfg = request.search if request.search is not None else (
            glove_search() if source == "glove" else None)
        seed = (request.search_seed if request.search_seed is not None
                else case_seed(hand.name, obj.name, request.grasp_type))
        key = (str(hand.source), str(obj.source), request.grasp_type, source, repr(cfg), seed,
               request.preshape, request.closed, request.engine)
        if key in self._memory:
            return self._memory[key]
        path = self.path(hand, obj, request.grasp_type) if source != "glove" else None
        if path is not None and path.exists():
            resolved = _from_file(path, hand, obj, request.grasp_type, "search")
        elif not self.allow_search:
            raise GraspSimError(f"{path}: no searched plan for {hand.name} "
                                f"{request.grasp_type} on {obj.name} (plan the case first)")
        else:
            record, _ = search_case(world, request, cfg, seed, trial)
            if path is not None:
                from graspsim.sim.plan_file import save_plan

                save_plan(record, path)
                resolved = _from_file(path, hand, obj, request.grasp_type, "search")
            else:
                plan = record.to_plan(obj.rest_pose)
                resolved = ResolvedPlan(plan, source, plan_id(plan), info=dict(record.search))
        self._memory[key] = resolved
        return resolved


#: stage1_score written for a plan whose source is not stage 1 (it has no stage-1 score)
RULE_STAGE1_SCORE = -100.0


def search_case(world, request: TrialRequest, config, seed: int,
                trial: Callable[[GraspPlan, int], TrialResult], space=None, progress=None):
    """Search the request's case in ``world``; returns the PlanRecord (stage 2 via ``trial``)
    and the search statistics (evaluations, candidates/s, seconds per stage, posture space).

    ``space``: a built posture space to search in (default: the config's posture_space).
    """
    from graspsim.sim.plan_file import record_from_plan
    from graspsim.sim.search import SCORE_TERMS, SearchConfig, search_grasp

    cfg = config or SearchConfig()
    hand, obj = world.hand, world.object
    prior, extra = None, ()
    if request.preshape is not None:
        prior = glove_prior(hand, dict(request.preshape),
                            None if request.closed is None else dict(request.closed),
                            request.grasp_type)
        shipped = _library(hand, obj, request.grasp_type)
        if shipped is not None:  # a shipped plan of the case competes with the glove's
            extra = (("library", shipped.plan),)
    kept, stats, tries = None, None, 0
    for attempt in range(max(1, cfg.tries)):  # SearchConfig.tries: next seeds while short
        tries += 1
        got = search_grasp(world, request.grasp_type, cfg, seed=seed + attempt, trial=trial,
                           space=space, prior=prior, extra=extra, progress=progress)
        if stats is None:
            stats = dict(got[2])
        else:
            for k in ("evaluations", "stage1_s", "stage2_s"):
                stats[k] += got[2][k]
        if kept is None or got[0].success > kept[0].success:
            kept = (got[0], got[1], seed + attempt)
        if kept[0].success >= 1.0:
            break
    best, top, kept_seed = kept
    rule = [c for c in top if c.source == "rule"]
    info = {"seed": kept_seed, "budget": cfg.budget, "top_k": cfg.top_k,
            "evaluations": stats["evaluations"], "tries": tries,
            "stage1_s": round(stats["stage1_s"], 3), "stage2_s": round(stats["stage2_s"], 3),
            "candidates": [round(c.success, 3) for c in top],
            "rule_success": round(rule[0].success, 3) if rule else None,
            "source": best.source}
    if best.source == "search":
        info["terms"] = {k: round(float(v), 6) for k, v in best.terms.items()}
        info["weights"] = {k: getattr(cfg, w) for k, (w, _) in SCORE_TERMS.items()}
        info["friction_edges"] = cfg.friction_edges
    if stats["posture_space"] != "rule":
        info["posture_space"] = stats["posture_space"]
    if request.preshape is not None:
        info["prior"] = "glove"
    score = round(best.score, 6) if best.source == "search" else RULE_STAGE1_SCORE
    record = record_from_plan(best.plan, hand.name, obj.name, request.grasp_type,
                              obj.rest_pose, stage1_score=score, epsilon=round(best.epsilon, 6),
                              touching=best.touching, success=best.success, seeds=cfg.seeds,
                              search=info)
    return record, stats


#: how far the glove prior's closing line reaches past the glove's hold posture, as a share
#: of the way from the pre-shape to it: a held posture is where the fingers touch, and a
#: position-controlled robot finger grips only with its target beyond the contact
GLOVE_REACH = 0.5


def glove_prior(hand, preshape: dict, closed: dict | None, grasp_type: str
                ) -> tuple[dict, dict]:
    """The centre of the search around a glove grasp: its pre-shape, and a closing posture
    ``GLOVE_REACH`` past the glove's hold posture (the type's closed posture without one)."""
    if closed is None:
        return preshape, dict(hand.grasps[grasp_type].closed)
    names = set(preshape) | set(closed)
    far = {n: closed.get(n, preshape.get(n, 0.0))
           + GLOVE_REACH * (closed.get(n, 0.0) - preshape.get(n, 0.0)) for n in names}
    return preshape, far


def _from_file(path: Path, hand, obj, grasp_type: str, source: str) -> ResolvedPlan:
    from graspsim.sim.plan_file import load_plan

    record = load_plan(path, hand)
    if record.object != obj.name:
        raise SpecError(path, "object", f"plan is for {record.object!r}, not {obj.name!r}")
    if record.grasp_type != grasp_type:
        raise SpecError(path, "grasp_type", f"a {record.grasp_type} plan, not {grasp_type}")
    return ResolvedPlan(record.to_plan(obj.rest_pose), source, file_id(path), str(path),
                        dict(record.search))


def _rule(hand, obj, request: TrialRequest) -> ResolvedPlan:
    from graspsim.sim.planner import rule_plan

    plan = rule_plan(hand, obj, request.grasp_type,
                     None if request.preshape is None else dict(request.preshape),
                     None if request.closed is None else dict(request.closed))
    return ResolvedPlan(plan, "rule", plan_id(plan))


def _library(hand, obj, grasp_type: str) -> ResolvedPlan | None:
    from graspsim.sim.plan_file import plan_path

    path = plan_path(hand, obj.name, grasp_type)
    if not path.exists():
        return None
    return _from_file(path, hand, obj, grasp_type, "library")


def plan_kind(source: str | GraspPlan, hand, obj, grasp_type: str) -> str:
    """What a plan source gives this case: ``given``, ``rule``, ``library``, ``search``,
    ``glove`` or ``file`` (the one place a source is decided; nothing is computed)."""
    from graspsim.sim.plan_file import plan_path

    if isinstance(source, GraspPlan):
        return "given"
    if source in ("library", "library+search"):
        if plan_path(hand, obj.name, grasp_type).exists():
            return "library"
        return "rule" if source == "library" else "search"
    if source in ("rule", "search", "glove"):
        return source
    return "file"


def needs_search(source: str, hand, obj, grasp_type: str) -> bool:
    """Whether ``source`` would search this case (no shipped plan stands in for it)."""
    return plan_kind(source, hand, obj, grasp_type) == "search"


def choose_plan(request: TrialRequest, world, book: PlanBook | None = None) -> ResolvedPlan:
    """The plan of a request in ``world`` (which holds its hand and object): where a plan
    source becomes a plan (``plan_kind`` says which kind)."""
    hand, obj, source = world.hand, world.object, request.plan
    if request.grasp_type not in hand.grasps:
        raise UnknownNameError(f"grasp type of hand {hand.name}", request.grasp_type,
                               list(hand.grasps))
    kind = plan_kind(source, hand, obj, request.grasp_type)
    if kind == "given":
        return ResolvedPlan(source, "given", plan_id(source))
    if kind == "rule":
        return _rule(hand, obj, request)
    if kind == "library":
        return _library(hand, obj, request.grasp_type)
    if kind in ("search", "glove"):
        book = book if book is not None else PlanBook()
        return book.searched(world, request, kind, stage2_trials(request, world))
    return _from_file(Path(check_plan_source(source)), hand, obj, request.grasp_type, "file")


def stage2_trials(request: TrialRequest, world) -> Callable[[GraspPlan, int], TrialResult]:
    """The planner's stage-2 trial of a candidate plan: the request's case and config, the
    candidate as its plan, nominal world (plans are shared by every sweep value)."""

    def trial(plan: GraspPlan, seed: int) -> TrialResult:
        return run_request(replace(request, plan=plan, seed=seed, world=WorldOverrides()), world)

    return trial


def run_request(request: TrialRequest, world, book: PlanBook | None = None,
                observer: Callable | None = None) -> TrialResult:
    """Run a request in ``world`` (holding its hand and object): choose the plan, apply the
    world overrides, run the protocol; the result names the plan's source and id."""
    resolved = choose_plan(request, world, book)
    return run_resolved(request, world, resolved, observer)


def trial_in(world, grasp_type: str, plan: str | GraspPlan = "library", seed: int = 0,
             config: TrialConfig | None = None, **values: float) -> TrialResult:
    """A request for ``world``'s own hand and object, run in it (scripts, benches, tests);
    ``values`` set trial and world parameters by name (sim/parameters.py)."""
    request = TrialRequest.with_values(world.hand.name, world.object.name, grasp_type, seed,
                                       values, plan=plan, config=config)
    return run_request(request, world)


def run_resolved(request: TrialRequest, world, resolved: ResolvedPlan,
                 observer: Callable | None = None) -> TrialResult:
    """Run a request whose plan :func:`choose_plan` already resolved (``observer``, when
    given, watches every step instead of the world's own ``on_step``)."""
    previous = world.on_step
    if observer is not None:
        world.on_step = observer
    try:
        with request.world.applied(world):
            result = run_trial(world, request.grasp_type, resolved.plan, config=request.config,
                               seed=request.seed)
    finally:
        world.on_step = previous
    return replace(result, plan_source=resolved.source, plan_id=resolved.plan_id,
                   engine=getattr(world, "engine", DEFAULT_ENGINE))


class TrialRunner:
    """Runs requests: one World per (hand, object) and the loaded specs, kept for reuse."""

    def __init__(self, settings=None, book: PlanBook | None = None):
        self.settings = settings
        self.book = book if book is not None else PlanBook()
        self._worlds: dict[tuple[str, str], object] = {}
        self._specs: dict[tuple[str, str], object] = {}

    def hand(self, name: str):
        """The loaded hand spec of a request's ``hand``."""
        if ("hand", name) not in self._specs:
            from graspsim.hands import load_hand

            self._specs[("hand", name)] = load_hand(name)
        return self._specs[("hand", name)]

    def object(self, name: str):
        """The loaded object spec of a request's ``object``."""
        if ("object", name) not in self._specs:
            from graspsim.scene import load_object

            self._specs[("object", name)] = load_object(name)
        return self._specs[("object", name)]

    def adopt(self, spec) -> None:
        """Use an already loaded hand or object spec for requests that name it."""
        kind = "hand" if hasattr(spec, "grasps") else "object"
        self._specs[(kind, spec.name)] = spec

    def world(self, request: TrialRequest):
        """The world of the request's engine, hand and object (built on first use)."""
        hand, obj = self.hand(request.hand), self.object(request.object)
        key = (request.engine, str(hand.source), str(obj.source))
        if key not in self._worlds:
            from graspsim.sim.engines import open_world

            world = open_world(request.engine, self.settings)
            world.add_hand(hand)
            world.add_object(obj)
            self._worlds[key] = world
        return self._worlds[key]

    def resolve(self, request: TrialRequest) -> ResolvedPlan:
        """The plan the request would run (searching now if its source searches)."""
        return choose_plan(request, self.world(request), self.book)

    def run(self, request: TrialRequest, observer: Callable | None = None,
            resolved: ResolvedPlan | None = None) -> TrialResult:
        """Run one request; ``observer`` watches every physics step of the trial."""
        world = self.world(request)
        if resolved is None:
            resolved = choose_plan(request, world, self.book)
        return run_resolved(request, world, resolved, observer)

    def close(self) -> None:
        """Close every world (the specs and plans stay)."""
        for world in self._worlds.values():
            world.close()
        self._worlds.clear()

    def __enter__(self) -> TrialRunner:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
