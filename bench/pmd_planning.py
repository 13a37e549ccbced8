"""Planning in the PMD space (seed 000 §IV.A): the planner of ``sim/search.py`` with the same
budget on the same cases in each posture space: 3 PMDs, the full joint space, 3 eigengrasps
(PCA of the hand's hold postures over the shipped grasp recordings) and, for reference, the
issue-12 default ``rule`` (the rule's postures plus offsets along the PMD basis).

    .venv/bin/python bench/pmd_planning.py                       # SAH, 12 shipped cases (~3 min)
    .venv/bin/python bench/pmd_planning.py --hands sah,bh3 --budget 480 --search-seeds 0,1,2 \\
        --eval-seeds 10                                          # the bigger run

Every case and space gets the same stage-1 budget (candidates), the same stage-2 budget
(top-k candidates x seeds) and the rule's own plan does not compete in any space
(``include_rule=False``); a search whose every candidate collides has no plan (0 successes,
counted under "no plan"). A chosen plan is then tested on held-out trial seeds (100, 101, ...)
in a fresh world: that is the success rate reported. Prints tables, then one JSON line.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections import defaultdict

TYPES = ("hook", "power", "cylindrical", "lateral_pinch", "chuck")


def evaluate(hand, obj, grasp, plan, seeds) -> int:
    """Successes of a plan over trial seeds, in a fresh world."""
    from graspsim.sim.request import trial_in
    from graspsim.sim.world import World

    with World() as world:
        world.add_hand(hand)
        world.add_object(obj)
        return sum(trial_in(world, grasp, plan, seed=s).success for s in seeds)


def split_label(label: str, closing: str = "hand") -> tuple[str, str]:
    """``pmd:3`` -> ("pmd:3", closing); ``joints@space`` -> ("joints", "space")."""
    name, _, how = label.partition("@")
    return name, how or closing


def build_spaces(hand, labels) -> tuple[dict, dict]:
    """Each posture space of the hand (None: rule) and the seconds it took to build."""
    from graspsim.pmd.posture_space import posture_space

    spaces, seconds = {}, {}
    for label in labels:
        t0 = time.perf_counter()
        name = split_label(label)[0]
        spaces[label] = None if name == "rule" else posture_space(hand, name)
        seconds[label] = round(time.perf_counter() - t0, 2)
    return spaces, seconds


def run(hands, labels, budget, top_k, seeds, search_seeds, eval_seeds, closing="hand",
        cases=None, origin="space") -> dict:
    """Plan every (hand, case, space, search seed); returns the rows and the summaries."""
    from graspsim.errors import SimulationError
    from graspsim.hands import load_hand
    from graspsim.scene import load_object
    from graspsim.sim.library import library_cases, plan_case
    from graspsim.sim.search import SearchConfig

    rows, build = [], {}
    held = list(range(100, 100 + eval_seeds))
    for h in hands:
        hand = load_hand(h)
        spaces, build[h] = build_spaces(hand, labels)
        for _, o, g in library_cases((h,)):
            if cases and f"{o}:{g}" not in cases:
                continue
            obj = load_object(o)
            for label in labels:
                name, how = split_label(label, closing)
                cfg = SearchConfig(budget=budget, top_k=top_k, seeds=seeds, include_rule=False,
                                   posture_space=name, closing=how, space_origin=origin)
                for s in search_seeds:
                    t0 = time.perf_counter()
                    try:
                        rec, stats = plan_case(hand, obj, g, cfg, seed=s, space=spaces[label])
                    except SimulationError as exc:  # every candidate collided: no plan
                        if "no collision-free candidate" not in str(exc):
                            raise
                        rec, stats = None, {"stage1_s": time.perf_counter() - t0,
                                            "evaluations": budget, "verified": 0}
                    wall = time.perf_counter() - t0
                    ok = evaluate(hand, obj, g, rec.to_plan(obj.rest_pose), held) if rec else 0
                    row = {"hand": h, "object": o, "grasp": g, "space": label, "seed": s,
                           "success": ok, "trials": len(held), "no_plan": rec is None,
                           "stage2": rec.success if rec else 0.0,
                           "plan_s": round(wall, 2), "stage1_s": round(stats["stage1_s"], 2),
                           "evaluations": stats["evaluations"],
                           "stage2_trials": stats["verified"] * seeds,
                           "touching": list(rec.touching) if rec else []}
                    rows.append(row)
                    what = (f"(stage 2 {rec.success:.2f})" if rec else
                            "(no collision-free candidate)")
                    print(f"  {h:5} {o:12} {g:14} {label:8} seed {s}: {ok:2}/{len(held)} "
                          f"{what}  {wall:5.1f} s  {stats['evaluations']} cand + "
                          f"{row['stage2_trials']} trials  touching "
                          f"{','.join(row['touching']) or '-'}", flush=True)
    return {"rows": rows, "build_s": build}


def summarise(rows, labels) -> dict:
    """Success rate, planning time and candidates per hand x space (and per grasp type)."""
    out: dict = {}
    by = defaultdict(list)
    for r in rows:
        by[(r["hand"], r["space"])].append(r)
    for (h, label), rs in by.items():
        per_type = {}
        for t in TYPES:
            sel = [r for r in rs if r["grasp"] == t]
            if sel:
                per_type[t] = [sum(r["success"] for r in sel), sum(r["trials"] for r in sel)]
        wins = sum(r["success"] for r in rs)
        trials = sum(r["trials"] for r in rs)
        times = [r["plan_s"] for r in rs]
        out[f"{h}/{label}"] = {
            "success": round(wins / trials, 3), "successes": wins, "trials": trials,
            "cases_with_a_hold": sum(r["success"] > 0 for r in rs), "cases": len(rs),
            "no_plan": sum(r["no_plan"] for r in rs),
            "per_type": per_type,
            "plan_s_median": round(statistics.median(times), 2),
            "plan_s_mean": round(statistics.mean(times), 2),
            "plan_s_max": round(max(times), 2),
            "stage1_candidates": sum(r["evaluations"] for r in rs),
            "stage2_trials": sum(r["stage2_trials"] for r in rs)}
    return out


def print_tables(rows, summary, labels, hands) -> None:
    """Per-case table (held-out successes, planning seconds) and the summary per space."""
    for h in hands:
        cases = sorted({(r["object"], r["grasp"]) for r in rows if r["hand"] == h})
        print(f"\n{h}: held-out successes (planning s) per case and posture space")
        print(f"{'object':12} {'grasp':14} " + " ".join(f"{lab:>16}" for lab in labels))
        for o, g in cases:
            cells = []
            for lab in labels:
                sel = [r for r in rows if (r["hand"], r["object"], r["grasp"], r["space"])
                       == (h, o, g, lab)]
                s, n = sum(r["success"] for r in sel), sum(r["trials"] for r in sel)
                t = statistics.mean(r["plan_s"] for r in sel)
                cells.append(f"{s:>3}/{n:<3} ({t:4.1f} s)")
            print(f"{o:12} {g:14} " + " ".join(f"{c:>16}" for c in cells))
        print(f"\n{h}: per posture space")
        print(f"{'space':8} {'success':>14} {'cases held':>10} " +
              " ".join(f"{t:>13}" for t in TYPES) +
              f" {'plan s med/max':>15} {'stage-1 cand':>12} {'stage-2 trials':>14}"
              f" {'no plan':>7}")
        for lab in labels:
            s = summary[f"{h}/{lab}"]
            types = [f"{s['per_type'][t][0]}/{s['per_type'][t][1]}" if t in s["per_type"]
                     else "-" for t in TYPES]
            print(f"{lab:8} {100 * s['success']:5.1f}% ({s['successes']}/{s['trials']})"
                  f" {s['cases_with_a_hold']:>4}/{s['cases']:<5} "
                  + " ".join(f"{c:>13}" for c in types)
                  + f" {s['plan_s_median']:>7.1f}/{s['plan_s_max']:<7.1f}"
                  f" {s['stage1_candidates']:>12} {s['stage2_trials']:>14} {s['no_plan']:>7}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hands", default="sah", help="comma-separated (default sah)")
    ap.add_argument("--spaces", default="pmd:3,joints,eigen:3,rule",
                    help="posture spaces (default pmd:3,joints,eigen:3,rule)")
    ap.add_argument("--budget", type=int, default=240, help="stage-1 candidates (default 240)")
    ap.add_argument("--top-k", type=int, default=3, help="stage-2 candidates (default 3)")
    ap.add_argument("--seeds", type=int, default=3, help="stage-2 seeds each (default 3)")
    ap.add_argument("--search-seeds", default="0", help="search seeds, comma-separated")
    ap.add_argument("--eval-seeds", type=int, default=5,
                    help="held-out trial seeds per plan (default 5: seeds 100..104)")
    ap.add_argument("--closing", choices=("hand", "space"), default="hand",
                    help="SearchConfig.closing of every space without an @closing suffix "
                         "(e.g. joints@space); default hand")
    ap.add_argument("--origin", choices=("space", "grasp"), default="space",
                    help="SearchConfig.space_origin of every space (default space)")
    ap.add_argument("--cases", default="",
                    help="only these cases, comma-separated object:grasp (default: all)")
    args = ap.parse_args(argv)
    hands = tuple(args.hands.split(","))
    labels = tuple(args.spaces.split(","))
    search_seeds = [int(s) for s in args.search_seeds.split(",")]
    t0 = time.perf_counter()
    cases = set(filter(None, args.cases.split(",")))
    result = run(hands, labels, args.budget, args.top_k, args.seeds, search_seeds,
                 args.eval_seeds, args.closing, cases, args.origin)
    summary = summarise(result["rows"], labels)
    print_tables(result["rows"], summary, labels, hands)
    print(f"\nbuilding the spaces (s): {result['build_s']}")
    figures = {"settings": {"hands": hands, "spaces": labels, "budget": args.budget,
                            "top_k": args.top_k, "seeds": args.seeds,
                            "search_seeds": search_seeds, "eval_seeds": args.eval_seeds,
                            "closing": args.closing, "origin": args.origin,
                            "cases": sorted(cases) or "all"},
               "summary": summary, "build_s": result["build_s"],
               "cases": [{k: r[k] for k in ("hand", "object", "grasp", "space", "seed",
                                            "success", "trials", "plan_s")}
                         for r in result["rows"]],
               "seconds": round(time.perf_counter() - t0, 1)}
    print(json.dumps(figures))
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
