"""Which candidate posture `hands import` keeps for a grasp type: by rule trials, or by planned
trials where the rule trials are blind.

Every candidate is first tried as the type's posture with the planner's rule plan, a few seeds
per reference object (``refine.py``). An experiment runs ``plan: search``, whose search is
centred on the kept posture, so the rule plan's outcome only stands in for the searched one.
For a wrap grasp (power, cylindrical) it may stand in badly: a posture whose rule plan holds
nothing on a tall object can still be the centre from which the search holds it, and the one
whose rule plan holds most on the others a centre from which the search holds nothing there
(the penta5 fixture: its power posture kept on a ball by rule trials, then 0/20 searched trials
on the can and bottle, where the first-guess cylindrical posture as centre held 18/20). When the
rule trials are *blind* for a wrap grasp (some reference object held by no candidate's rule
plan), the candidates of a small pool (``planned_pool``: the type's and the other wrap types'
first guesses, then the best by rule trials, ``POOL`` at most) are scored by planned trials
instead: the search centred on the candidate on each reference object, its plan tried a few
seeds. The most held wins; ties go to more rule trials held, then to the earlier candidate.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from graspsim.handimport.offsets import WRAP_TYPES

#: candidates scored by planned trials when the rule trials are blind (each costs a search
#: per reference object: the budget of the planned choice)
POOL = 3


@dataclass(frozen=True)
class Choice:
    """The kept candidate and how it was chosen."""

    index: int
    planned: dict[int, int] = field(default_factory=dict)  # candidate -> planned trials held
    blind: tuple[int, ...] = ()  # reference objects no candidate's rule plan held

    @property
    def by_plans(self) -> bool:
        """Whether planned trials (not rule trials) chose the candidate."""
        return bool(self.planned)


def blind_objects(held: Sequence[Sequence[int]]) -> tuple[int, ...]:
    """The reference objects (columns of ``held[candidate][object]``, rule trials held) that
    no candidate's rule plan held in any trial."""
    if not held:
        return ()
    return tuple(j for j in range(len(held[0])) if all(row[j] == 0 for row in held))


def planned_pool(totals: Sequence[int], firsts: Sequence[int], size: int = POOL) -> list[int]:
    """Candidates to plan: the first guesses ``firsts`` in order, then the rest by rule trials
    held (``totals``; ties: the earlier), distinct, ``size`` at most."""
    pool: list[int] = []
    by_rule = sorted(range(len(totals)), key=lambda i: (-totals[i], i))
    for i in [*firsts, *by_rule]:
        if i not in pool and 0 <= i < len(totals):
            pool.append(i)
    return pool[:size]


def choose_posture(grasp_type: str, held: Sequence[Sequence[int]], firsts: Sequence[int],
                   planned: Callable[[int], int], size: int = POOL) -> Choice:
    """The kept candidate of ``held[candidate][object]`` (rule trials held): the most held
    rule trials, unless the type wraps and the rule trials are blind on some object, then the
    most held planned trials (``planned(candidate)``) over ``planned_pool``."""
    totals = [sum(row) for row in held]
    by_rule = max(range(len(totals)), key=lambda i: (totals[i], -i))
    blind = blind_objects(held)
    if grasp_type not in WRAP_TYPES or not blind:
        return Choice(by_rule)
    scores = {i: planned(i) for i in planned_pool(totals, firsts, size)}
    best = max(scores, key=lambda i: (scores[i], totals[i], -i))
    return Choice(best, scores, blind)
