"""``graspsim experiment ...``: run an experiment spec into a results folder, report on it."""

from __future__ import annotations

import argparse
import json
import sys

from graspsim.cli._numbers import nonnegative_int, positive_int
from graspsim.experiments.executors import BACKENDS


def register(subparsers) -> None:
    """Add the ``experiment`` command with ``run``, ``report`` and ``show``."""
    p = subparsers.add_parser(
        "experiment", help="batch grasp trials from a spec; hand-comparison reports",
        description="Batch trials over hands x objects x grasp types x seeds x parameter "
                    "sweeps, stored one Parquet row per trial (resumable), and reports.")
    sub = p.add_subparsers(dest="experiment_command", metavar="SUBCOMMAND")

    q = sub.add_parser(
        "run", help="run (or resume) an experiment into a results folder",
        description="Runs every trial of SPEC not yet stored in OUT. Each trial's seed depends "
                    "only on its key, so results do not depend on order, workers or backend. "
                    "Re-running the same command after an interruption finishes the rest.")
    q.add_argument("spec", help="experiment YAML, or a shipped one by name (hands = "
                                "experiments/hands.yaml)")
    q.add_argument("-o", "--output", required=True, metavar="OUT", help="results folder")
    q.add_argument("--jobs", type=positive_int, default=1, help="worker processes (default 1)")
    q.add_argument("--backend", choices=BACKENDS, default="local",
                   help="local process pool (default) or ray")
    q.add_argument("--address", help="Ray cluster address (default: start a local Ray)")
    q.add_argument("--chunk", type=positive_int, default=10,
                   help="trials per task, all of one (hand, object) (default 10)")
    q.add_argument("--force", action="store_true",
                   help="replace a results folder holding another experiment")
    q.add_argument("--quiet", action="store_true", help="no progress bar")
    q.add_argument("--json", action="store_true", help="print the summary as JSON only")
    q.set_defaults(func=_run)

    q = sub.add_parser("show", help="validate a spec and count its trials")
    q.add_argument("spec", help="experiment YAML")
    q.add_argument("--json", action="store_true", help="print JSON only")
    q.set_defaults(func=_show)

    q = sub.add_parser(
        "report", help="write report.md, report.html and plots from a results folder",
        description="Success per hand x grasp type with Wilson 95 % intervals, per object, "
                    "failure reasons, epsilon, sweep curves and a ranking of hands.")
    q.add_argument("results", help="results folder written by 'experiment run'")
    q.add_argument("-o", "--output", required=True, metavar="DIR", help="report folder")
    q.add_argument("--rrd-failures", type=nonnegative_int, default=0, metavar="K",
                   help="re-run K failing trials with a rerun recording each (DIR/failures/)")
    q.add_argument("--force", action="store_true", help="replace an existing report")
    q.add_argument("--json", action="store_true", help="print the summary tables as JSON only")
    q.set_defaults(func=_report)


def _run(args: argparse.Namespace) -> int:
    from graspsim.experiments.runner import run_experiment
    from graspsim.experiments.spec import load_experiment

    spec = load_experiment(args.spec)
    summary = run_experiment(spec, args.output, jobs=args.jobs, backend=args.backend,
                             address=args.address, force=args.force,
                             quiet=args.quiet or args.json, chunk_size=args.chunk)
    if args.json:
        print(json.dumps({"folder": str(summary.folder), "total": summary.total,
                          "skipped": summary.skipped, "ran": summary.ran,
                          "failed": summary.failed, "seconds": round(summary.seconds, 3),
                          "trials_per_s": round(summary.rate, 4),
                          "interrupted": summary.interrupted}))
    else:
        print(summary.text(), file=sys.stderr if summary.interrupted else sys.stdout)
    if summary.interrupted:
        import signal

        return 128 + int(signal.Signals[summary.interrupted])
    return 0


def _show(args: argparse.Namespace) -> int:
    from graspsim.experiments.spec import expand, load_experiment

    spec = load_experiment(args.spec)
    keys = expand(spec)
    info = {**spec.to_dict(), "spec_hash": spec.hash, "trials": len(keys)}
    if args.json:
        print(json.dumps(info))
        return 0
    print(f"{spec.name}: {len(keys)} trials (spec hash {spec.hash})")
    for k, v in info.items():
        if k not in ("name", "trials", "spec_hash"):
            print(f"  {k:<12} {v}")
    return 0


def _report(args: argparse.Namespace) -> int:
    from graspsim.experiments.report import write_report

    report = write_report(args.results, args.output, rrd_failures=args.rrd_failures,
                          force=args.force)
    if args.json:
        print(json.dumps(report.to_dict()))
    else:
        print(report.summary_text())
    return 0
