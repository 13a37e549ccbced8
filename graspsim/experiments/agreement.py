"""Where two physics engines agree: the same experiment keys run in each, compared trial by trial.

A stored row's key names its engine (experiments/spec.py); the same key without the engine is
the same trial (same hand, object, grasp type, seed and parameters, same seed value) in
another engine. ``engine_agreement`` pairs them and reports the per-trial verdict agreement,
the confusion of verdicts (held, or the reason: the phase where the grasp was lost), success
per hand and grasp type in each engine, whether the hand ranking is the same, and the cases
that disagree most.
"""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass, field

from graspsim.sim.engine import DEFAULT_ENGINE


def verdict(success: bool, reason) -> str:
    """A trial's verdict: ``held``, or the reason it failed."""
    return "held" if bool(success) else str(reason)


def _trial_id(key: str) -> str:
    """The key of a row without its engine (the same trial in every engine)."""
    return json.dumps(json.loads(key)[:5], separators=(",", ":"))


def _engine_of(row) -> str:
    parts = json.loads(row["key"])
    return parts[5] if len(parts) > 5 else DEFAULT_ENGINE


@dataclass
class Agreement:
    """Two engines' verdicts on the same trials."""

    engines: tuple[str, str]
    trials: int  # trials that ran in both engines
    agree: int  # same verdict (held, or the same reason)
    success_agree: int  # same success
    confusion: dict[tuple[str, str], int]
    successes: dict[str, dict[str, tuple[int, int]]]  # engine -> hand -> (held, n)
    by_type: dict[str, dict[tuple[str, str], tuple[int, int]]]  # engine -> (hand, type) -> ..
    rankings: dict[str, list[str]]
    cases: list[tuple[str, str, str, int, int]] = field(default_factory=list)  # worst first

    @property
    def rate(self) -> float:
        """Fraction of trials with the same verdict."""
        return self.agree / self.trials if self.trials else float("nan")

    @property
    def same_ranking(self) -> bool:
        """True when both engines rank the hands in the same order."""
        a, b = self.engines
        return self.rankings[a] == self.rankings[b]

    def to_dict(self) -> dict:
        """Plain JSON."""
        return {"engines": list(self.engines), "trials": self.trials,
                "agreement": round(self.rate, 4), "success_agreement":
                    round(self.success_agree / self.trials, 4) if self.trials else None,
                "confusion": {f"{a} -> {b}": n for (a, b), n in sorted(self.confusion.items())},
                "successes": {e: {h: list(v) for h, v in hs.items()}
                              for e, hs in self.successes.items()},
                "rankings": self.rankings, "same_ranking": self.same_ranking,
                "disagreeing_cases": [list(c) for c in self.cases]}


def engine_agreement(frame, engines: tuple[str, str] | None = None) -> Agreement | None:
    """Compare the verdicts of two engines over the rows of ``frame`` (a results frame);
    None when the rows hold fewer than two engines."""
    ran = frame[frame["status"] == "ok"]
    if not len(ran):
        return None
    ran = ran.assign(_engine=[_engine_of(r) for _, r in ran.iterrows()],
                     _trial=[_trial_id(k) for k in ran["key"]])
    present = sorted(set(ran["_engine"]), key=lambda e: (e != DEFAULT_ENGINE, e))
    if engines is None:
        if len(present) < 2:
            return None
        engines = (present[0], present[1])
    a, b = engines
    by = {e: {r["_trial"]: r for _, r in ran[ran["_engine"] == e].iterrows()} for e in engines}
    both = sorted(set(by[a]) & set(by[b]))
    confusion: Counter = Counter()
    agree = success_agree = 0
    per_case: dict[tuple[str, str, str], list[int]] = {}
    for t in both:
        ra, rb = by[a][t], by[b][t]
        va, vb = verdict(ra["success"], ra["reason"]), verdict(rb["success"], rb["reason"])
        confusion[(va, vb)] += 1
        agree += va == vb
        success_agree += bool(ra["success"]) == bool(rb["success"])
        case = (ra["hand"], ra["object"], ra["grasp_type"])
        per_case.setdefault(case, [0, 0])
        per_case[case][0] += va != vb
        per_case[case][1] += 1
    successes: dict[str, dict[str, tuple[int, int]]] = {}
    by_type: dict[str, dict[tuple[str, str], tuple[int, int]]] = {}
    rankings: dict[str, list[str]] = {}
    for e in engines:
        rows = [by[e][t] for t in both]
        hands: dict[str, list[int]] = {}
        types: dict[tuple[str, str], list[int]] = {}
        for r in rows:
            hands.setdefault(r["hand"], [0, 0])
            hands[r["hand"]][0] += bool(r["success"])
            hands[r["hand"]][1] += 1
            k = (r["hand"], r["grasp_type"])
            types.setdefault(k, [0, 0])
            types[k][0] += bool(r["success"])
            types[k][1] += 1
        successes[e] = {h: (v[0], v[1]) for h, v in sorted(hands.items())}
        by_type[e] = {k: (v[0], v[1]) for k, v in sorted(types.items())}
        rankings[e] = sorted(hands, key=lambda h: (-hands[h][0] / hands[h][1], h))
    cases = sorted(((h, o, g, d, n) for (h, o, g), (d, n) in per_case.items() if d),
                   key=lambda c: (-c[3], c[:3]))
    return Agreement((a, b), len(both), agree, success_agree, dict(confusion), successes,
                     by_type, rankings, cases)
