"""The same grasp trials in both physics engines, in one run: trial rate and verdicts side by side.

For each hand, every (object, grasp type) case the hand and object both support (or the
``--cases`` given) runs ``--seeds`` seeds in PyBullet and in MuJoCo, interleaved trial by
trial so that machine load hits both engines alike. Prints one line per hand (trials/s in each
engine, their ratio, per-trial verdict agreement, successes) and, last, one JSON line with
every figure and the verdict confusion (PyBullet reason -> MuJoCo reason -> count).
The machine is shared: compare the ratios, not the rates.
Usage: python bench/engines.py [--hands sah,bh3] [--seeds 2] [--cases can_66:cylindrical,...]
"""

from __future__ import annotations

import argparse
import json
import time
from collections import Counter

from graspsim.hands import load_hand
from graspsim.scene import list_objects, load_object
from graspsim.sim.request import TrialRequest, TrialRunner

ENGINES = ("pybullet", "mujoco")


def cases_of(hand_name: str, given: list[tuple[str, str]] | None) -> list[tuple[str, str]]:
    """(object, grasp type) cases of a hand: the given ones, else every suited one."""
    if given:
        return given
    hand = load_hand(hand_name)
    out = []
    for o in list_objects():
        for g in load_object(o).grasp_types:
            if g in hand.grasps:
                out.append((o, g))
    return out


def verdict(result) -> str:
    """The trial's verdict: held, or the reason it failed."""
    return "held" if result.success else str(result.reason)


def bench_hand(name: str, cases: list[tuple[str, str]], seeds: int) -> dict:
    """Run every case and seed in both engines; times, verdicts and their agreement."""
    seconds = dict.fromkeys(ENGINES, 0.0)
    steps = dict.fromkeys(ENGINES, 0)
    verdicts: dict[str, list[str]] = {e: [] for e in ENGINES}
    with TrialRunner() as runner:
        for obj, grasp in cases:
            for engine in ENGINES:  # warm-up: worlds, plans, caches
                runner.run(TrialRequest(name, obj, grasp, 2**31 - 1, engine=engine))
            for seed in range(seeds):
                for engine in ENGINES:
                    request = TrialRequest(name, obj, grasp, seed, engine=engine)
                    world = runner.world(request)
                    s0, t0 = world.steps, time.perf_counter()
                    result = runner.run(request)
                    seconds[engine] += time.perf_counter() - t0
                    steps[engine] += world.steps - s0
                    verdicts[engine].append(verdict(result))
    n = len(verdicts["pybullet"])
    rate = {e: n / seconds[e] for e in ENGINES}
    pairs = list(zip(verdicts["pybullet"], verdicts["mujoco"], strict=True))
    return {
        "hand": name, "trials": n, "cases": [f"{o}:{g}" for o, g in cases],
        "trials_per_s": {e: round(rate[e], 2) for e in ENGINES},
        "steps_per_s": {e: round(steps[e] / seconds[e]) for e in ENGINES},
        "rate_ratio": round(rate["mujoco"] / rate["pybullet"], 2),
        "agreement": round(sum(a == b for a, b in pairs) / n, 3),
        "success_agreement": round(sum((a == "held") == (b == "held") for a, b in pairs) / n, 3),
        "successes": {e: sum(v == "held" for v in verdicts[e]) for e in ENGINES},
        "confusion": {f"{a} -> {b}": c for (a, b), c in sorted(Counter(pairs).items())},
    }


def main() -> None:
    """Parse the arguments, run both engines per hand, print the table and one JSON line."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hands", default="sah")
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--cases", default="can_66:cylindrical",
                    help="object:grasp,... ('all': every suited case of each hand)")
    args = ap.parse_args()
    given = None if args.cases == "all" else [
        tuple(c.split(":")) for c in args.cases.split(",")]
    rows = [bench_hand(h, cases_of(h, given), args.seeds) for h in args.hands.split(",")]
    for r in rows:
        rate = r["trials_per_s"]
        print(f"{r['hand']:6} {r['trials']:4d} trials  pybullet {rate['pybullet']:6.2f}/s  "
              f"mujoco {rate['mujoco']:6.2f}/s  ratio {r['rate_ratio']:5.2f}  "
              f"verdicts agree {r['agreement']:.0%} (success {r['success_agreement']:.0%})  "
              f"held {r['successes']['pybullet']} vs {r['successes']['mujoco']}")
    print(json.dumps({"bench": "engines", "seeds": args.seeds, "hands": rows}))


if __name__ == "__main__":
    main()
