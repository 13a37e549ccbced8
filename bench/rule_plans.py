"""Rule-plan success on the shipped cases: every hand x shipped object x suited type, N seeds.

Each trial runs ``graspsim.sim.trial.run_trial`` with an explicit plan,
``rule_plan(hand, obj, grasp_type)`` (no library plan, no search), so the figure measures the
rule alone. One process, one world per (hand, object). Prints a table per hand and case, then
one JSON line with every count.

    .venv/bin/python bench/rule_plans.py [--seeds 5] [--hands human,bh3,sah]
"""

from __future__ import annotations

import argparse
import json
import time

from graspsim.hands import load_hand
from graspsim.scene import list_objects, load_object
from graspsim.sim.planner import rule_plan
from graspsim.sim.trial import run_trial
from graspsim.sim.world import World

HANDS = ("human", "bh3", "sah")


def bench(hands: tuple[str, ...], seeds: int) -> dict:
    """Successes per (hand, object, type) over seeds 0..seeds-1 with the rule plan."""
    cases: dict[str, dict] = {}
    for h in hands:
        hand = load_hand(h)
        for name in list_objects():
            obj = load_object(name)
            types = [t for t in obj.grasp_types if t in hand.grasps]
            if not types:
                continue
            with World() as world:
                world.add_hand(hand)
                world.add_object(obj)
                for g in types:
                    plan = rule_plan(hand, obj, g)
                    results = [run_trial(world, g, plan=plan, seed=s) for s in range(seeds)]
                    ok = sum(r.success for r in results)
                    reasons = sorted({r.reason for r in results if r.reason})
                    cases[f"{h}/{name}/{g}"] = {"ok": ok, "n": seeds, "reasons": reasons}
                    print(f"  {h:6} {name:12} {g:14} {ok}/{seeds}  {' '.join(reasons)}",
                          flush=True)
    return cases


def main() -> None:
    """Run the bench and print the per-hand table and the JSON line."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--hands", default=",".join(HANDS))
    args = ap.parse_args()
    hands = tuple(h for h in args.hands.split(",") if h)
    t0 = time.perf_counter()
    cases = bench(hands, args.seeds)
    per_hand = {}
    print(f"\n{'hand':6} {'success':>9} {'cases':>6}")
    for h in hands:
        rows = [c for k, c in cases.items() if k.split("/")[0] == h]
        ok, n = sum(c["ok"] for c in rows), sum(c["n"] for c in rows)
        per_hand[h] = {"ok": ok, "n": n, "rate": ok / n if n else None}
        print(f"{h:6} {ok:4}/{n:<4} {len(rows):6}")
    total_ok = sum(v["ok"] for v in per_hand.values())
    total_n = sum(v["n"] for v in per_hand.values())
    print(f"{'all':6} {total_ok:4}/{total_n:<4}  ({time.perf_counter() - t0:.0f} s)")
    print(json.dumps({"bench": "rule_plans", "seeds": args.seeds, "per_hand": per_hand,
                      "cases": {k: c["ok"] for k, c in cases.items()}}))


if __name__ == "__main__":
    main()
