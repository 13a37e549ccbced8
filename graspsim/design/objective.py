"""A hand's planned-grasp success on a set of objects, through the experiment engine.

Each (hand, object) is one experiment (``plan: search``: every case planned in its folder,
then each seed tried in physics) in ``FOLDER/<object>/``; a folder already holding the
experiment's rows is resumed, not re-run. Successes count per grasp type; a failed trial (the
simulator raised) counts as a trial that did not hold.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from graspsim.design.spec import DesignSpec


@dataclass
class Tally:
    """Successes and trials per grasp type (and per object)."""

    by_type: dict[str, list[int]] = field(default_factory=dict)  # type -> [successes, n]
    by_object: dict[str, list[int]] = field(default_factory=dict)

    def add(self, obj: str, grasp_type: str, success: bool) -> None:
        """Count one trial."""
        for table, key in ((self.by_type, grasp_type), (self.by_object, obj)):
            cell = table.setdefault(key, [0, 0])
            cell[0] += int(success)
            cell[1] += 1

    @property
    def successes(self) -> int:
        """Successful trials in all."""
        return sum(s for s, _ in self.by_type.values())

    @property
    def trials(self) -> int:
        """Trials in all."""
        return sum(n for _, n in self.by_type.values())

    @property
    def rate(self) -> float:
        """The success rate (0 when nothing ran)."""
        return self.successes / self.trials if self.trials else 0.0

    def to_dict(self) -> dict:
        """Plain JSON."""
        return {"successes": self.successes, "trials": self.trials, "rate": self.rate,
                "by_type": {k: list(v) for k, v in sorted(self.by_type.items())},
                "by_object": {k: list(v) for k, v in sorted(self.by_object.items())}}

    @classmethod
    def from_dict(cls, data: dict) -> Tally:
        """The inverse of :meth:`to_dict`."""
        return cls({k: list(v) for k, v in data.get("by_type", {}).items()},
                   {k: list(v) for k, v in data.get("by_object", {}).items()})


@dataclass(frozen=True)
class Engine:
    """How the experiments run: jobs, backend (local or ray) and its address."""

    jobs: int = 1
    backend: str = "local"
    address: str | None = None


def experiment_for(spec: DesignSpec, hand: str | Path, obj: str, seeds: int,
                   grasp_types: tuple[str, ...] | None, plan: str = "search"):
    """The experiment spec of one hand on one object (the design spec's search and trial)."""
    from graspsim.experiments.spec import parse_experiment

    data = {"name": f"{spec.name}-{Path(hand).name}-{Path(obj).name}",
            "hands": [str(Path(hand).resolve())], "objects": [obj],
            "grasp_types": "suited" if grasp_types is None else list(grasp_types),
            "seeds": seeds, "plan": plan, "search": dict(spec.search),
            "trial": dict(spec.trial)}
    return parse_experiment(data, spec.source)


def object_folder_name(obj: str) -> str:
    """The results sub-folder of an object (its name, or its folder's name)."""
    return Path(obj).name


def score_hand(spec: DesignSpec, hand: str | Path, objects: tuple[str, ...], seeds: int,
               grasp_types: tuple[str, ...] | None, folder: str | Path, engine: Engine,
               after_object: Callable[[int, Tally], bool] | None = None) -> tuple[Tally, int]:
    """Run ``hand`` on each object in turn; returns the tally and how many objects ran.

    ``after_object(k, tally)`` is called after the k-th object (1-based); returning False
    stops the scoring there (a pruned design).
    """
    from graspsim.experiments.runner import run_experiment
    from graspsim.experiments.store import read_results

    tally = Tally()
    folder = Path(folder)
    for k, obj in enumerate(objects, start=1):
        out = folder / object_folder_name(obj)
        espec = experiment_for(spec, hand, obj, seeds, grasp_types)
        out.parent.mkdir(parents=True, exist_ok=True)
        run_experiment(espec, out, jobs=engine.jobs, backend=engine.backend,
                       address=engine.address, quiet=True, handle_signals=False)
        frame = read_results(out)
        for row in frame.itertuples(index=False):
            if row.status in ("ok", "failed"):
                tally.add(object_folder_name(obj), row.grasp_type,
                          bool(row.status == "ok" and row.success))
        if after_object is not None and not after_object(k, tally):
            return tally, k
    return tally, len(objects)
