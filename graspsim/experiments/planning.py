"""An experiment's planning phase: each (hand, object, grasp type) a searching plan source
needs is planned once, into the results folder's ``_plans/``, before its trials run (the
leading ``_`` keeps ``pandas.read_parquet(FOLDER)`` from reading the plans as data).

A case is planned by the trial request's door (``sim/request.py``: a PlanBook on the folder),
with the search seed derived from the case's names, on the same pool or Ray cluster as the
trials. A plan file is written atomically, so after a ``kill -9`` every finished case is kept
and a re-run plans only the others; every seed and sweep value of the case reuses its plan.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from graspsim.experiments.spec import ExperimentSpec, TrialKey
from graspsim.experiments.store import PLANS_DIR


@dataclass(frozen=True)
class PlanChunk:
    """One case to plan, with what a worker needs to plan it."""

    hand: str  # what load_hand is given
    object: str  # what load_object is given
    grasp_type: str
    source: str  # the spec's plan source (search or library+search)
    folder: str  # the results folder's _plans/
    search: tuple[tuple[str, int], ...]  # SearchConfig overrides of the spec
    trial: tuple[tuple[str, float], ...]  # fixed parameter values (stage 2 runs with them)

    def split(self) -> list[PlanChunk]:
        """A case is not divisible."""
        return [self]

    def died_rows(self, error: str) -> list[dict]:
        """The outcome of a case whose worker died."""
        return [{"case": self.case, "error": error}]

    @property
    def case(self) -> str:
        """hand/object/type (the names of the loaded specs are not known before loading)."""
        return f"{Path(self.hand).name}/{Path(self.object).name}/{self.grasp_type}"

    def run(self) -> list[dict]:
        """Plan the case in this process; one outcome dict (seconds, or the error)."""
        from graspsim.experiments.executors import _runner
        from graspsim.sim.request import PlanBook, TrialRequest
        from graspsim.sim.search import SearchConfig

        start = time.perf_counter()
        runner = _runner(self.folder)
        try:
            request = TrialRequest.with_values(
                self.hand, self.object, self.grasp_type, 0, dict(self.trial),
                plan=self.source, search=SearchConfig(**dict(self.search)))
            book = PlanBook(self.folder, search=True)
            from graspsim.sim.request import choose_plan

            resolved = choose_plan(request, runner.world(request), book)
        except Exception as exc:  # noqa: BLE001 - a case that cannot be planned is reported
            runner.close()
            return [{"case": self.case, "error": f"{type(exc).__name__}: {exc}",
                     "seconds": time.perf_counter() - start}]
        return [{"case": self.case, "error": "", "plan_id": resolved.plan_id,
                 "seconds": time.perf_counter() - start}]


def plan_chunks(spec: ExperimentSpec, keys: Iterable[TrialKey], out: Path) -> list[PlanChunk]:
    """The cases of ``keys`` the spec's plan source must search that have no plan file yet."""
    from graspsim.hands import load_hand
    from graspsim.scene import load_object
    from graspsim.sim.request import SEARCHING, PlanBook, needs_search

    if spec.plan not in SEARCHING:
        return []
    folder = Path(out) / PLANS_DIR
    book = PlanBook(folder, search=False)  # where each case's searched plan is kept
    hands, objects, chunks, seen = {}, {}, [], set()
    search = tuple(sorted(spec.search.items()))
    trial = tuple(sorted(spec.trial.items()))
    for key in keys:
        case = (key.hand, key.object, key.grasp_type)
        if case in seen:
            continue
        seen.add(case)
        hand = hands.setdefault(key.hand, load_hand(spec.hands[key.hand]))
        obj = objects.setdefault(key.object, load_object(spec.objects[key.object]))
        if key.grasp_type not in hand.grasps or not needs_search(spec.plan, hand, obj,
                                                                  key.grasp_type):
            continue
        if book.path(hand, obj, key.grasp_type).exists():
            continue
        chunks.append(PlanChunk(spec.hands[key.hand], spec.objects[key.object], key.grasp_type,
                                spec.plan, str(folder), search, trial))
    return chunks
