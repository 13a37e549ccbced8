"""``graspsim plan``: search a grasp per (hand, object, type) and verify it in physics."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from graspsim.cli._numbers import nonnegative_int, positive_int
from graspsim.sim.engine import DEFAULT_ENGINE, ENGINES
from graspsim.types import GRASP_TYPES


def register(subparsers) -> None:
    """Add the ``plan`` sub-command."""
    p = subparsers.add_parser(
        "plan", help="plan grasps: kinematic search (auto-grasp + epsilon), physics verification",
        description="Stage 1 (numpy geometry, no physics engine) searches the palm pose "
                    "(approach tilt, roll, sideways shift, "
                    "stand-off cast until touch) and synergy amplitudes around the grasp "
                    "type's rule with the cross-entropy method, closing each finger until it "
                    "touches and scoring the contacts by epsilon; stage 2 runs the best "
                    "candidates through the trial protocol on jittered seeds. Writes one "
                    "JSON plan file per case.")
    p.add_argument("--hand", help="hand name or hand.yaml path")
    p.add_argument("--object", help="object name or object.yaml path")
    p.add_argument("--grasp", help=f"grasp type ({', '.join(GRASP_TYPES)}); default: every "
                                   "type the object suits and the hand has")
    p.add_argument("--budget", type=positive_int, default=480,
                   help="stage-1 candidates (default 480)")
    p.add_argument("--top-k", type=positive_int, default=4, help="stage-2 candidates (default 4)")
    p.add_argument("--seeds", type=positive_int, default=4, help="stage-2 seeds each (default 4)")
    p.add_argument("--seed", type=nonnegative_int, default=0, help="search seed (default 0)")
    p.add_argument("--tries", type=positive_int, default=3, metavar="N",
                   help="search again with the next search seeds (SEED+1, ...) while stage 2 "
                        "verifies the best below every seed, up to N searches, and keep the "
                        "plan that verified best (the first on a tie; default 3)")
    p.add_argument("--engine", choices=ENGINES, default=DEFAULT_ENGINE,
                   help="physics engine of stage 2 (default pybullet; mujoco needs the "
                        "graspsim[mujoco] extra)")
    p.add_argument("--posture-space", default="rule", metavar="SPACE",
                   help="what the search moves the fingers in (seed 000 IV.A): rule (default: "
                        "the rule's postures plus 3 offsets along the hand's PMD basis, as "
                        "the shipped plans were made), joints (every independent joint), "
                        "pmd:M (the first M PMDs of models/<hand>/pmd/, inside their 90%% "
                        "box), eigen:M (the first M eigengrasps: PCA of the hand's hold "
                        "postures over the shipped grasp recordings, 90%% box)")
    p.add_argument("--out", metavar="PATH",
                   help="plan file (one case) or folder (several); default: print only")
    p.add_argument("--library", action="store_true",
                   help="plan every shipped hand x object x suited type into each hand's "
                        "models/<hand>/plans/ folder (with --hand: that hand only)")
    p.add_argument("--force", action="store_true", help="overwrite existing plan files")
    p.add_argument("--json", action="store_true", help="print JSON only")
    p.add_argument("--quiet", action="store_true",
                   help="no progress bar (it shows only on a terminal, on stderr)")
    p.set_defaults(func=_plan)


#: a physics trial counts as this many stage-1 candidates in the progress estimate
#: (bench/planner.py --part speed measures the ratio)
TRIAL_WEIGHT = 300


class _Progress:
    """One bar over every case's work (stage-1 candidates, stage-2 trials weighted) with an
    estimate, on stderr; nothing when quiet or stderr is not a terminal."""

    def __init__(self, cases: int, cfg, quiet: bool):
        self.bar = None
        self.trials = (cfg.top_k + int(cfg.include_rule)) * cfg.seeds
        self.per_case = cfg.budget + self.trials * TRIAL_WEIGHT
        self.done = 0.0  # work of finished cases
        if not quiet and sys.stderr.isatty():
            from tqdm import tqdm

            tqdm.monitor_interval = 0
            self.bar = tqdm(total=cases * self.per_case, unit="", dynamic_ncols=True,
                            smoothing=0.1, file=sys.stderr,
                            bar_format="{l_bar}{bar}| {elapsed}<{remaining} {postfix}")

    def case(self, label: str):
        """The callback of one case (``search_grasp``'s progress), or None when off."""
        if self.bar is None:
            return None
        self.bar.set_postfix_str(label, refresh=False)
        budget, trials = self.per_case - self.trials * TRIAL_WEIGHT, self.trials

        def report(stage: str, done: int, total: int) -> None:
            if stage == "stage1":
                work = budget * done / max(total, 1)
            else:
                work = budget + trials * TRIAL_WEIGHT * done / max(total, 1)
            self.bar.n = self.done + work
            self.bar.set_postfix_str(f"{label} {stage} {done}/{total}", refresh=False)
            self.bar.refresh()

        return report

    def finish_case(self) -> None:
        if self.bar is not None:
            self.done += self.per_case
            self.bar.n = self.done
            self.bar.refresh()

    def write(self, line: str) -> None:
        """Print a result line on stdout without breaking the bar."""
        if self.bar is None:
            print(line, flush=True)
        else:
            self.bar.write(line, file=sys.stdout)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _cases(args) -> list[tuple[str, str, str]]:
    from graspsim.errors import GraspSimError, UnknownNameError
    from graspsim.hands import load_hand
    from graspsim.scene import load_object
    from graspsim.sim.library import library_cases

    if args.library:  # --hand narrows the library to one hand's plans
        return library_cases((args.hand,)) if args.hand else library_cases()
    if not args.hand or not args.object:
        raise GraspSimError("plan: --hand and --object are required (or --library)")
    if args.grasp and args.grasp not in GRASP_TYPES:
        raise UnknownNameError("grasp type", args.grasp, GRASP_TYPES)
    hand, obj = load_hand(args.hand), load_object(args.object)
    types = [args.grasp] if args.grasp else [g for g in obj.grasp_types if g in hand.grasps]
    for g in types:
        if g not in hand.grasps:
            raise UnknownNameError(f"grasp type of hand {hand.name}", g, list(hand.grasps))
    return [(args.hand, args.object, g) for g in types]


def _plan(args: argparse.Namespace) -> int:
    from graspsim.errors import GraspSimError
    from graspsim.hands import load_hand
    from graspsim.scene import load_object
    from graspsim.sim.plan_file import plan_path
    from graspsim.sim.search import SearchConfig

    cases = _cases(args)
    cfg = SearchConfig(budget=args.budget, top_k=args.top_k, seeds=args.seeds,
                       posture_space=args.posture_space, tries=args.tries)
    targets = []
    for h, o, g in cases:
        hand, obj = load_hand(h), load_object(o)
        if args.library:
            target = plan_path(hand, obj.name, g)
        elif args.out and len(cases) == 1 and Path(args.out).suffix == ".json":
            target = Path(args.out)
        elif args.out:
            target = Path(args.out) / f"{obj.name}__{g}.json"
        else:
            target = None
        if target is not None and target.exists() and not args.force:
            raise GraspSimError(f"{target}: exists (use --force to overwrite)")
        targets.append((hand, obj, g, target))
    spaces = {}
    if args.posture_space != "rule":  # unknown spaces and hands without a basis fail here
        from graspsim.pmd.posture_space import posture_space

        for hand, _, _, _ in targets:
            spaces.setdefault(hand.name, posture_space(hand, args.posture_space))
    out = []
    bar = _Progress(len(targets), cfg, args.quiet)
    try:
        for hand, obj, g, target in targets:
            out.append(_plan_one(args, cfg, bar, hand, obj, g, target, len(targets),
                                 spaces.get(hand.name)))
    finally:
        bar.close()
    if args.json:
        print(json.dumps(out))
    return 0


def _plan_one(args, cfg, bar: _Progress, hand, obj, g: str, target, n_cases: int,
              space) -> dict:
    from graspsim.sim.library import plan_case
    from graspsim.sim.plan_file import save_plan

    record, stats = plan_case(hand, obj, g, cfg, seed=args.seed, space=space,
                              progress=bar.case(f"{hand.name}/{obj.name}/{g}"),
                              engine=args.engine)
    bar.finish_case()
    if target is not None:
        save_plan(record, target, force=args.force)
    entry = {"hand": hand.name, "object": obj.name, "grasp_type": g,
             "success": record.success, "seeds": record.seeds, "epsilon": record.epsilon,
             "touching": list(record.touching),
             "candidates_per_s": round(stats["candidates_per_s"], 1),
             "seconds": round(stats["stage1_s"] + stats["stage2_s"], 2),
             "search_seed": record.search.get("seed"), "searches": record.search["tries"],
             "posture_space": stats["posture_space"], "evaluations": stats["evaluations"],
             "wrote": str(target) if target else None}
    if not args.json:
        bar.write(f"{hand.name:6} {obj.name:12} {g:14} stage2 "
                  f"{record.success * record.seeds:.0f}/{record.seeds}  eps "
                  f"{record.epsilon:7.4f}  touching {','.join(record.touching) or '-':24} "
                  f"{entry['candidates_per_s']:6.1f} cand/s  {entry['seconds']:5.1f} s"
                  + (f"  -> {target}" if target else ""))
        if target is None and n_cases == 1:
            json.dump(record.to_dict(), sys.stdout, indent=1, sort_keys=True)
            print()
    return entry
