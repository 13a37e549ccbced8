"""Rule-plan success on the shipped cases: every hand x shipped object x suited type, N seeds.

Each trial runs ``graspsim.sim.trial.run_trial`` with an explicit plan,
``rule_plan(hand, obj, grasp_type)`` (no library plan, no search), so the figure measures the
rule alone. One process, one world per (hand, object). Prints a table per hand and case, then
one JSON line with every count.

Some shipped cases are chaotic: a palm pose moved by a nanometre changes which seeds hold.
``--perturb P`` runs each case again with P copies of its plan, each moved by a seeded
random 1 nm and 1e-8 rad (nothing a grasp can feel), and prints the range of each hand's
total over the copies: the noise floor a change of the rule has to be judged against.

    .venv/bin/python bench/rule_plans.py [--seeds 5] [--hands human,bh3,sah] [--perturb 0]
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace

import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.hands import load_hand
from graspsim.scene import list_objects, load_object
from graspsim.sim.planner import GraspPlan, rule_plan
from graspsim.sim.trial import run_trial
from graspsim.sim.world import World

HANDS = ("human", "bh3", "sah")


def nudged(plan: GraspPlan, rng: np.random.Generator) -> GraspPlan:
    """The plan with its palm moved by about 1 nm and turned by about 1e-8 rad."""
    turn = Rotation.from_rotvec(rng.normal(scale=1e-8, size=3))
    quat = (turn * Rotation.from_quat(plan.palm_orientation)).as_quat()
    return replace(plan, palm_position=plan.palm_position + rng.normal(scale=1e-9, size=3),
                   palm_orientation=quat)


def bench(hands: tuple[str, ...], seeds: int, perturb: int) -> dict:
    """Successes per (hand, object, type) over seeds 0..seeds-1: the plan, then nudged copies."""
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
                    rng = np.random.default_rng([len(cases), 2026])  # same nudges every run
                    plans = [plan] + [nudged(plan, rng) for _ in range(perturb)]
                    oks, reasons = [], set()
                    for p in plans:
                        results = [run_trial(world, g, plan=p, seed=s) for s in range(seeds)]
                        oks.append(sum(r.success for r in results))
                        reasons |= {r.reason for r in results if r.reason}
                    cases[f"{h}/{name}/{g}"] = {"ok": oks[0], "nudged": oks[1:], "n": seeds}
                    spread = f"  nudged {min(oks[1:])}-{max(oks[1:])}" if perturb else ""
                    print(f"  {h:6} {name:12} {g:14} {oks[0]}/{seeds}{spread}  "
                          f"{' '.join(sorted(reasons))}", flush=True)
    return cases


def main() -> None:
    """Run the bench and print the per-hand table and the JSON line."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--hands", default=",".join(HANDS))
    ap.add_argument("--perturb", type=int, default=0, help="nudged copies of each plan")
    args = ap.parse_args()
    hands = tuple(h for h in args.hands.split(",") if h)
    t0 = time.perf_counter()
    cases = bench(hands, args.seeds, args.perturb)
    per_hand = {}
    print(f"\n{'hand':6} {'success':>9} {'cases':>6}  nudged copies: total min-max")
    for h in hands:
        rows = [c for k, c in cases.items() if k.split("/")[0] == h]
        ok, n = sum(c["ok"] for c in rows), sum(c["n"] for c in rows)
        totals = [sum(c["nudged"][k] for c in rows) for k in range(args.perturb)]
        per_hand[h] = {"ok": ok, "n": n, "rate": ok / n if n else None, "nudged": totals}
        spread = f"  {min(totals)}-{max(totals)}" if totals else ""
        print(f"{h:6} {ok:4}/{n:<4} {len(rows):6}{spread}")
    total_ok = sum(v["ok"] for v in per_hand.values())
    total_n = sum(v["n"] for v in per_hand.values())
    print(f"{'all':6} {total_ok:4}/{total_n:<4}  ({time.perf_counter() - t0:.0f} s)")
    print(json.dumps({"bench": "rule_plans", "seeds": args.seeds, "perturb": args.perturb,
                      "per_hand": per_hand,
                      "cases": {k: [c["ok"], *c["nudged"]] for k, c in cases.items()}}))


if __name__ == "__main__":
    main()
