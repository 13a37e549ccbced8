"""The human hand's posture basis: the PCA of its hand.yaml postures against a PMD basis fitted
from glove recordings (issue 21 item 5). Plans a few human cases with each basis (the rule
posture space: offsets along the basis around the rule's postures) and scores every plan on
held-out trial seeds. One process, one core; a few minutes.

    .venv/bin/python bench/human_basis.py            # hand.yaml PCA vs models/human/pmd
    .venv/bin/python bench/human_basis.py --basis /tmp/b1 /tmp/b2   # other bases too
    .venv/bin/python bench/human_basis.py --per-type 2 --search-seeds 2

Each basis is tried on a copy of models/human in a temporary folder (with or without its
``pmd/``), so the search sees exactly one basis. Prints a table, then one JSON line.
"""

from __future__ import annotations

import argparse
import json
import shutil
import tempfile
import time
from pathlib import Path

from graspsim.assets import data_dir

TYPES = ("hook", "power", "cylindrical", "lateral_pinch", "chuck")


def _hand_copy(folder: Path, basis: Path | None):
    """models/human copied into ``folder`` with ``basis`` as its pmd/ (None: no basis)."""
    from graspsim.hands import load_hand

    src = data_dir("models") / "human"
    shutil.copy(src / "hand.yaml", folder / "hand.yaml")
    if basis is not None:
        shutil.copytree(basis, folder / "pmd")
    return load_hand(folder / "hand.yaml")


def _cases(per_type: int) -> list[tuple[str, str]]:
    from graspsim.sim.library import library_cases

    out, seen = [], {t: 0 for t in TYPES}
    for _, o, g in library_cases(["human"]):
        if seen[g] < per_type:
            out.append((o, g))
            seen[g] += 1
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--basis", nargs="*", type=Path, default=None,
                    help="fitted basis folders (default: models/human/pmd)")
    ap.add_argument("--skip-pca", action="store_true", help="only the fitted bases")
    ap.add_argument("--per-type", type=int, default=1, help="shipped cases per grasp type")
    ap.add_argument("--search-seeds", type=int, default=1)
    ap.add_argument("--cases", default=None, help="object/grasp,... instead of --per-type")
    ap.add_argument("--heldout", type=int, default=10, help="held-out trial seeds per plan")
    args = ap.parse_args(argv)

    from graspsim.scene import load_object
    from graspsim.sim.library import plan_case
    from graspsim.sim.request import trial_in
    from graspsim.sim.world import World

    bases: dict = {} if args.skip_pca else {"hand.yaml PCA": None}
    for b in args.basis if args.basis is not None else [data_dir("models") / "human" / "pmd"]:
        bases[str(b)] = b
    cases = ([tuple(c.split("/")) for c in args.cases.split(",")] if args.cases
             else _cases(args.per_type))
    heldout = range(20_000, 20_000 + args.heldout)
    figures: dict = {"cases": [f"{o}/{g}" for o, g in cases], "heldout_seeds": args.heldout,
                     "search_seeds": args.search_seeds, "bases": {}}
    for label, basis in bases.items():
        with tempfile.TemporaryDirectory() as tmp:
            hand = _hand_copy(Path(tmp), basis)
            rows, held, trials, t0 = {}, 0, 0, time.perf_counter()
            for o, g in cases:
                obj = load_object(o)
                for s in range(args.search_seeds):
                    rec, _ = plan_case(hand, obj, g, seed=s)
                    plan = rec.to_plan(obj.rest_pose)
                    with World() as world:
                        world.add_hand(hand)
                        world.add_object(obj)
                        k = sum(trial_in(world, g, plan, seed=t).success for t in heldout)
                    rows[f"{o}/{g}/s{s}"] = k
                    held, trials = held + k, trials + len(heldout)
                    print(f"  {label[-28:]:28} {o:12} {g:14} seed {s}: {k:2}/{len(heldout)} "
                          f"({rec.search.get('source', '?')})", flush=True)
            figures["bases"][label] = {"held": held, "trials": trials,
                                       "success": round(held / trials, 3), "per_case": rows,
                                       "wall_s": round(time.perf_counter() - t0, 1)}
            print(f"{label}: {held}/{trials} held ({100 * held / trials:.0f} %)", flush=True)
    print(json.dumps(figures))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
