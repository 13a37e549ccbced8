"""``graspsim demo``: the main job, shipped recordings through the whole pipeline."""

from __future__ import annotations

import argparse
from pathlib import Path

from graspsim.cli._inputs import add_grasp_args
from graspsim.cli._numbers import nonnegative_int, positive_int
from graspsim.cli.live import LiveViewing, add_live_args


def register(subparsers) -> None:
    """Add ``demo`` to the graspsim command."""
    p = subparsers.add_parser(
        "demo", help="the main job: replay shipped recordings through the whole pipeline",
        description=(
            "Replays the shipped glove recordings through the whole pipeline for the human "
            "hand, the BH3 and the SAH: recognises each grasp, pre-shapes and closes each "
            "robot hand on a matching object, tests the grasp in physics, prints a summary "
            "table and writes DIR/demo.rrd and DIR/results.csv. No hardware, no network."))
    p.add_argument("--out", default="demo-out", help="output folder (default: demo-out)")
    p.add_argument("--per-type", type=positive_int, default=3,
                   help="recordings replayed per grasp type (default: 3)")
    p.add_argument("--hands", default="human,bh3,sah", help="hands (default: human,bh3,sah)")
    p.add_argument("--classifier", default="default", help="classifier name or folder")
    p.add_argument("--recordings", default=None,
                   help="folder of subject folders of recordings (default: recordings/demo, "
                        "subjects the shipped classifiers were not trained on)")
    p.add_argument("--seed", type=nonnegative_int, default=0,
                   help="session seed; each trial's seed derives from it, the recording, the "
                        "grasp's index in it and the hand (default 0)")
    p.add_argument("--no-rrd", action="store_true", help="do not write demo.rrd")
    p.add_argument("--force", action="store_true",
                   help="replace results.csv / demo.rrd already in the output folder")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    add_grasp_args(p)
    add_live_args(p)
    p.set_defaults(func=_demo)


def _hands(text: str) -> tuple[str, ...]:
    """--hands as names: at least one, none twice."""
    from graspsim.errors import GraspSimError

    hands = tuple(h.strip() for h in text.split(",") if h.strip())
    if not hands:
        raise GraspSimError(f"--hands {text!r}: name at least one hand (e.g. human,bh3,sah)")
    dup = sorted({h for h in hands if hands.count(h) > 1})
    if dup:
        raise GraspSimError(f"--hands: {dup[0]!r} is named twice")
    return hands


def _per_type(args: argparse.Namespace) -> int:
    """--per-type, capped at the recordings there are (a note says so): none is replayed twice."""
    import sys

    from graspsim.pipeline.demo import recordings_per_type

    most = max(recordings_per_type(args.recordings).values(), default=0)
    if 0 < most < args.per_type:
        print(f"note: --per-type {args.per_type}: the demo recordings hold at most {most} per "
              f"grasp type; replaying {most} of each", file=sys.stderr)
        return most
    return args.per_type


def _demo(args: argparse.Namespace) -> int:
    from graspsim.pipeline.demo import run_demo
    from graspsim.safety import claim_output

    hands, per_type = _hands(args.hands), _per_type(args)
    with claim_output(args.out, force=args.force, folder=True,
                      outputs=("results.csv", "demo.rrd")), LiveViewing(args) as live:
        report = run_demo(out=Path(args.out), per_type=per_type, hands=hands,
                          classifier=args.classifier, recordings=args.recordings,
                          rrd=not args.no_rrd, progress=not args.quiet, seed=args.seed,
                          live=live.target, announce=live.started, grasp=args.grasp,
                          refine_budget=args.refine_budget)
        print(report.table())
        print(f"wrote {report.results_path}"
              + (f" and {report.rrd_path}" if report.rrd_path else ""))
    return 0
