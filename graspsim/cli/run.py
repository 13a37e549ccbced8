"""``graspsim run``: drive hands from a glove source and test each recognised grasp."""

from __future__ import annotations

import argparse
import contextlib

from graspsim.classify.choice import CONFIDENCE_THRESHOLD
from graspsim.cli._inputs import add_grasp_args, add_range_arg
from graspsim.cli._numbers import fraction, nonnegative_int, positive_float, positive_int
from graspsim.cli.live import LiveViewing, add_live_args
from graspsim.errors import GraspSimError
from graspsim.model.text import json_text


def register(subparsers) -> None:
    """Add ``run`` to the graspsim command."""
    p = subparsers.add_parser(
        "run", help="drive hands from a glove source and test each recognised grasp",
        description=(
            "The glove-to-grasp pipeline: glove frames -> calibration -> online grasp-type "
            "recognition -> pre-shape -> direct joint mapping -> each hand in its own PyBullet "
            "world -> a physics trial per robot hand at every recognised grasp. Sources: "
            "replay:FILE (as fast as possible), serial:PORT (live, real time), emulate (an "
            "emulated glove on a pseudo-terminal), synthetic (a generated subject)."))
    p.add_argument("--source", required=True,
                   help="replay:FILE | serial:PORT | emulate | synthetic")
    _session_args(p)
    p.add_argument("--column-map", metavar="YAML", help="column map for replay of text files")
    add_range_arg(p)
    p.add_argument("--calibration", metavar="YAML",
                   help="calibration (default: calibration.yaml beside a replayed file; "
                        "the emulated/synthetic glove's own calibration otherwise)")
    p.add_argument("--seconds", type=positive_float, default=None,
                   help="stop a live source after this long (default: until it ends)")
    p.add_argument("--baud", type=positive_int, default=115200, help="serial baud rate")
    p.add_argument("--glove", choices=("cyberglove", "stretch"), default="cyberglove",
                   help="glove family (stretch: seed 001, docs/stretch-glove.md)")
    p.add_argument("--subject", metavar="YAML",
                   help="stretch glove: the wearer's file from `graspsim glove personalise`")
    p.add_argument("--results", metavar="CSV", help="append each grasp's results to this CSV "
                   "(created with its header; an existing results file gets the new rows)")
    p.add_argument("--filter", choices=("none", "kalman"), default="none",
                   help="CyberGlove: Kalman-filter the calibrated angles (Eq. 1 of seed 001)")
    p.add_argument("--filter-session", metavar="CSV",
                   help="calibration session (label, phase columns) to fit the filter from "
                        "(default: a synthetic subject's calibration session)")
    p.add_argument("--follow", choices=("kinematic", "physics"), default="kinematic",
                   help="how hands follow the glove between grasps: joints set to the mapped "
                        "posture (default) or driven by their motors with physics steps")
    p.set_defaults(func=_run)


def _session_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--hands", default="human,bh3,sah",
                   help="comma-separated hands (default: human,bh3,sah)")
    p.add_argument("--object", help="object for every trial (default: the recording's, else "
                                    "the library object suited to the recognised type)")
    p.add_argument("--classifier", default="default", help="classifier name or folder")
    p.add_argument("--threshold", type=fraction, default=CONFIDENCE_THRESHOLD,
                   help="class probability below which the grasp type is 'unknown'")
    p.add_argument("--closing", choices=("type", "mapped"), default="mapped",
                   help="closing posture of the glove's grasp: the glove's mapped one "
                        "(default) or the grasp type's")
    add_grasp_args(p)
    p.add_argument("--seed", type=nonnegative_int, default=0,
                   help="session seed; each trial's seed derives from it, the recording, the "
                        "grasp's index in it and the hand (default 0)")
    p.add_argument("--mapping", default="direct",
                   help="direct (default) or pmd:M: robot joints projected into the hand's "
                        "M-PMD space (models/<hand>/pmd) and clipped to its 90 %% box")
    p.add_argument("--rrd", metavar="PATH", help="write a rerun recording here")
    p.add_argument("--force", action="store_true", help="replace an existing --rrd or --video file")
    p.add_argument("--video", metavar="MP4",
                   help="render the trials to an mp4 (tiny renderer, mp4v); without --rrd the "
                        "rerun file goes beside it")
    add_live_args(p)
    p.add_argument("--json", action="store_true", help="print JSON only")
    p.add_argument("--quiet", action="store_true", help="no progress output")


def _session_config(args):
    from graspsim.pipeline import SessionConfig

    hands = tuple(h.strip() for h in args.hands.split(",") if h.strip())
    if not hands:
        raise GraspSimError("--hands: name at least one hand")
    dup = sorted({h for h in hands if hands.count(h) > 1})
    if dup:
        raise GraspSimError(f"--hands: {dup[0]!r} is named twice")
    return SessionConfig(hands=hands, object=args.object, threshold=args.threshold,
                         closing=args.closing, seed=args.seed, grasp=args.grasp,
                         refine_budget=args.refine_budget,
                         follow=getattr(args, "follow", "kinematic"),
                         mapping=getattr(args, "mapping", "direct"))


def _run(args: argparse.Namespace) -> int:
    from graspsim.pipeline.runner import run_sources
    from graspsim.pipeline.sources import open_source

    config = _session_config(args)
    from graspsim.safety import claim_output

    with contextlib.ExitStack() as outputs, LiveViewing(args) as live:
        if args.results:
            outputs.enter_context(claim_output(args.results, append=True))
        for path in (args.rrd, args.video):
            if path:
                outputs.enter_context(claim_output(path, force=args.force))
        if args.glove == "stretch":  # seed 001's glove: Kalman joint angles (estimate/)
            from graspsim.pipeline.stretch_source import open_stretch_source

            source = open_stretch_source(args.source, args.subject, args.baud, args.seed,
                                         args.seconds)
        else:
            source = open_source(args.source, column_map=args.column_map,
                                 calibration=args.calibration, baud=args.baud, seed=args.seed,
                                 seconds=args.seconds,
                                 allow_out_of_range=args.allow_out_of_range)
        if args.filter == "kalman":
            from graspsim.estimate.angle_filter import kalman_filtered_source

            source = kalman_filtered_source(source, args.filter_session, args.seed)
        report = run_sources([source], config, args.classifier, rrd=args.rrd,
                             video=args.video, progress=not (args.quiet or args.json),
                             results=args.results, append_results=True, live=live.target,
                             announce=live.started)
        _print_report(args, report)
    return 0


def _print_report(args: argparse.Namespace, report) -> None:
    """The report table (or JSON) and the files written."""
    written = [str(p) for p in (report.results_path, report.rrd_path, args.video) if p]
    if args.json:
        print(json_text({**report.to_dict(), "wrote": written}))
        return
    print(report.table())
    if written:
        print("wrote " + " and ".join(written))
