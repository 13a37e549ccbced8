"""``graspsim design ...``: search a hand's parameters for grasp success, report on the study."""

from __future__ import annotations

import argparse
import json

from graspsim.cli._numbers import positive_int
from graspsim.experiments.executors import BACKENDS


def register(subparsers) -> None:
    """Add the ``design`` command with ``run``, ``show`` and ``report``."""
    p = subparsers.add_parser(
        "design", help="hand-design optimisation: search a hand's parameters (Optuna)",
        description="Designs are a base hand.yaml with numbers varied at their paths (links, "
                    "finger bases, palm, joint limits, synergy motors), judged by planned-grasp "
                    "success over training objects; the finalists also on held-out objects.")
    sub = p.add_subparsers(dest="design_command", metavar="SUBCOMMAND")
    p.set_defaults(func=lambda a: (p.print_help(), 2)[1])

    q = sub.add_parser(
        "run", help="run (or resume) a design study into a folder",
        description="Scores the base hand, then designs until the budget, then the finalists "
                    "on the held-out objects. The study is an SQLite database in OUT: the "
                    "same command resumes it after an interruption (even kill -9).")
    q.add_argument("spec", help="design spec YAML, or a shipped one by name (designs/: "
                                "bh3_links, sah_synergies; see docs/design-search.md)")
    q.add_argument("-o", "--output", required=True, metavar="DIR", help="study folder")
    q.add_argument("--budget", type=positive_int, help="designs in all (default: the spec's "
                                                       "optimiser.designs)")
    q.add_argument("--jobs", type=positive_int, default=1,
                   help="worker processes for each design's trials (default 1)")
    q.add_argument("--backend", choices=BACKENDS, default="local",
                   help="local process pool (default) or ray")
    q.add_argument("--address", help="Ray cluster address (default: start a local Ray)")
    q.add_argument("--force", action="store_true",
                   help="replace a folder holding another study (or other files)")
    q.add_argument("--quiet", action="store_true", help="no progress lines")
    q.add_argument("--json", action="store_true", help="print the summary as JSON only")
    q.set_defaults(func=_run)

    q = sub.add_parser("show", help="validate a design spec and list its parameters")
    q.add_argument("spec", help="design spec YAML, or a shipped one by name (bh3_links)")
    q.add_argument("--json", action="store_true", help="print JSON only")
    q.set_defaults(func=_show)

    q = sub.add_parser(
        "report", help="write report.md, figures and the best hand folders of a study",
        description="History, Pareto front (success vs actuated DOF), parameter importances, "
                    "success per grasp type of base vs best (training and held-out, Wilson "
                    "95 % intervals), a same-scale render of base and best.")
    q.add_argument("study", help="folder written by 'design run'")
    q.add_argument("-o", "--output", required=True, metavar="REPORT", help="report folder")
    q.add_argument("--top", type=positive_int, default=3, help="best designs to copy (3)")
    q.add_argument("--force", action="store_true", help="replace an existing report")
    q.add_argument("--json", action="store_true", help="print report.json only")
    q.set_defaults(func=_report)


def _run(args: argparse.Namespace) -> int:
    from graspsim.design.objective import Engine
    from graspsim.design.run import run_design_study
    from graspsim.design.spec import load_design

    spec = load_design(args.spec)
    summary = run_design_study(spec, args.output, args.budget,
                               Engine(args.jobs, args.backend, args.address), force=args.force,
                               quiet=args.quiet or args.json)
    if args.json:
        print(json.dumps({"folder": str(summary.folder), "budget": summary.budget,
                          "before": summary.before, "ran": summary.ran,
                          "pruned": summary.pruned, "rejected": summary.rejected,
                          "base": summary.base, "best": summary.best,
                          "heldout": summary.heldout, "seconds": summary.seconds}))
    else:
        print(summary.text())
    return 0


def _show(args: argparse.Namespace) -> int:
    from graspsim.design.build import base_values
    from graspsim.design.spec import load_design

    spec = load_design(args.spec)
    base = base_values(spec)
    if args.json:
        print(json.dumps({**spec.to_dict(), "designs": spec.designs, "hash": spec.hash,
                          "base_values": base}))
        return 0
    print(f"{spec.name}: base {spec.base}, {len(spec.parameters)} parameters, "
          f"{spec.designs} designs ({spec.sampler}, seed {spec.seed})")
    for p in spec.parameters:
        what = ("synergy motors" if p.synergies else
                f"{'x ' if p.scale else ''}{len(p.paths)} path(s): {', '.join(p.paths)}")
        b = base[p.name]
        print(f"  {p.name:<16} [{p.low:g}, {p.high:g}] base {'-' if b is None else f'{b:g}'}"
              f"  {what}")
    drawn = (spec.training_household or {}).get("count", 0)
    print(f"  training: {len(spec.objects) + drawn} objects ({drawn} generated) x {spec.seeds} "
          f"seeds; held-out: "
          f"{len(spec.heldout_objects) or (spec.household or {}).get('count', 0)} objects")
    return 0


def _report(args: argparse.Namespace) -> int:
    from graspsim.design.report import write_design_report
    from graspsim.safety import claim_output

    with claim_output(args.output, force=args.force, folder=True, outputs=None):
        summary = write_design_report(args.study, args.output, args.top)
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"wrote {args.output}/report.md ({', '.join(summary['figures'])})")
    return 0
