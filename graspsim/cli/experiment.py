"""``graspsim experiment ...``: run an experiment spec into a results folder, report on it."""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
from collections.abc import Iterator
from pathlib import Path

from graspsim.cli._numbers import nonnegative_int, positive_int
from graspsim.errors import GraspSimError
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
    q.add_argument("--jobs", type=positive_int, default=1,
                   help="worker processes (default 1; a local run is capped at the CPU count)")
    q.add_argument("--backend", choices=BACKENDS, default="local",
                   help="local process pool (default) or ray")
    q.add_argument("--address", help="Ray cluster address (default: start a local Ray)")
    q.add_argument("--chunk", type=positive_int, default=10,
                   help="trials per task, all of one (hand, object) (default 10)")
    q.add_argument("--force", action="store_true",
                   help="replace a results folder holding another experiment")
    q.add_argument("--rerun-changed", action="store_true",
                   help="re-run exactly the stored trials whose input files (hand, object, "
                        "plan files, graspsim version) changed, instead of refusing")
    q.add_argument("--yes", action="store_true",
                   help="run a spec of more than 100,000 trials (refused without it)")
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


def _cpus() -> int:
    """CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def _jobs(args: argparse.Namespace) -> int:
    """--jobs, capped at the CPU count for a local run (a note says so); a Ray cluster
    (--address) is not capped: its CPUs are not this machine's."""
    cpus = _cpus()
    if args.jobs <= cpus or (args.backend == "ray" and args.address):
        return args.jobs
    print(f"note: --jobs {args.jobs} is more than the {cpus} CPU(s) here; using {cpus}",
          file=sys.stderr)
    return cpus


def _folder_arg(path: str, flag: str) -> Path:
    """An output folder argument: refused in one line when it names a file."""
    folder = Path(path)
    if folder.exists() and not folder.is_dir():
        raise GraspSimError(f"{folder}: is a file; {flag} takes a folder")
    return folder


def _check_results_folder(folder: Path) -> None:
    """Refuse, in one line, a results folder whose manifest or parts graspsim did not write."""
    from graspsim.experiments.store import MANIFEST, PART_GLOB, read_manifest

    if not folder.is_dir():
        return
    if (folder / MANIFEST).is_file():
        read_manifest(folder)  # a truncated _experiment.json is one line, naming the file
    import pyarrow as pa
    import pyarrow.parquet as pq

    for part in sorted(folder.glob(PART_GLOB)):
        try:
            names = pq.read_schema(part).names
        except (pa.ArrowException, OSError):
            continue  # an unreadable part is the store's to handle (or the one-line backstop)
        if "key" not in names:
            raise GraspSimError(f"{part}: not a part written by 'graspsim experiment run' (no "
                                f"'key' column); move it out of {folder}")


def _clear_stale_lock(folder: Path) -> None:
    """Remove ``FOLDER/.lock`` when it names no writer and is old (a note says so)."""
    from graspsim.experiments.store import LOCK
    from graspsim.safety import remove_stale_empty_lock

    if remove_stale_empty_lock(folder / LOCK):
        print(f"note: {folder / LOCK} named no writer and is old: removed it (a run killed "
              "while taking the lock left it)", file=sys.stderr)


@contextlib.contextmanager
def _readable_results(folder: Path) -> Iterator[None]:
    """Turn a results file pyarrow or json cannot read into one line naming the folder."""
    import pyarrow as pa

    try:
        yield
    except (pa.ArrowException, json.JSONDecodeError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise GraspSimError(f"{folder}: a stored file cannot be read ({first}); move the "
                            "damaged file out of the folder and run again") from None


def _run(args: argparse.Namespace) -> int:
    import signal

    from graspsim.experiments.runner import Interrupted, run_experiment
    from graspsim.experiments.spec import load_experiment
    from graspsim.safety import interrupt_signals

    out = _folder_arg(args.output, "-o/--output")
    spec = load_experiment(args.spec)
    jobs = _jobs(args)
    _check_results_folder(out)
    _clear_stale_lock(out)
    # the first Ctrl-C/SIGTERM/SIGHUP stops the run cleanly; a second one cannot cut short the
    # closing of the workers and the store (which releases the lock)
    from graspsim.safety import Interrupted as Stopped

    summary = None
    try:
        with interrupt_signals((signal.SIGINT, signal.SIGTERM, signal.SIGHUP), Interrupted), \
                _readable_results(out):
            summary = run_experiment(spec, out, jobs=jobs, backend=args.backend,
                                     address=args.address, force=args.force,
                                     quiet=args.quiet or args.json, chunk_size=args.chunk,
                                     handle_signals=False, rerun_changed=args.rerun_changed,
                                     large=args.yes)
    except Interrupted as exc:
        name = signal.Signals(exc.signum).name
        if summary is None:  # while the folder was being opened, before any trial
            raise Stopped(f"no trial run; {out} as it was", name) from None
        # after the run had finished and closed its store: everything is kept
        summary.interrupted = summary.interrupted or name
    if args.json:
        print(json.dumps({"folder": str(summary.folder), "total": summary.total,
                          "skipped": summary.skipped, "ran": summary.ran,
                          "failed": summary.failed, "seconds": round(summary.seconds, 3),
                          "trials_per_s": round(summary.rate, 4),
                          "interrupted": summary.interrupted, "retried": summary.retried,
                          "changed": summary.changed, "notes": summary.notes,
                          "planned": summary.planned, "plan_failed": summary.plan_failed,
                          "planning_s": round(summary.planning_s, 3)}))
    else:
        print(summary.text(), file=sys.stderr if summary.interrupted else sys.stdout)
    if summary.interrupted:
        return 128 + int(signal.Signals[summary.interrupted])
    return 0


def _names(mapping: dict[str, str]) -> str:
    """``a, b, mine (models/mine)``: names, with the folder where it is not the name."""
    return ", ".join(k if v == k else f"{k} ({v})" for k, v in mapping.items()) or "none"


def _numbers(values) -> str:
    return ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in values)


def show_lines(info: dict) -> list[str]:
    """The spec as readable lines (``experiment show``): names, counts, settings."""
    seeds = info["seeds"]
    consecutive = seeds == list(range(seeds[0], seeds[0] + len(seeds))) if seeds else False
    types = info["grasp_types"]
    lines = [
        f"  {'hands':<12} {_names(info['hands'])}",
        f"  {'objects':<12} {_names(info['objects'])}",
        f"  {'grasp types':<12} " + ("suited (each object's own grasp types)" if types is None
                                      else ", ".join(types)),
        f"  {'seeds':<12} {len(seeds)}" + (f" ({seeds[0]}..{seeds[-1]})" if consecutive and
                                            len(seeds) > 1 else f" ({_numbers(seeds)})"),
        f"  {'sweep':<12} " + ("; ".join(f"{k}: {_numbers(v)}" for k, v in info["sweep"].items())
                                or "none"),
        f"  {'trial':<12} " + (", ".join(f"{k} = {_numbers([v])}" for k, v in
                                          info["trial"].items()) or "defaults"),
        f"  {'plan':<12} {info['plan']}",
    ]
    return lines


def _show(args: argparse.Namespace) -> int:
    from graspsim.experiments.runner import LARGE_EXPERIMENT
    from graspsim.experiments.spec import load_experiment, trial_count

    spec = load_experiment(args.spec)
    count = trial_count(spec)  # counted, not listed: a huge sweep is shown, never expanded
    info = {**spec.to_dict(), "spec_hash": spec.hash, "trials": count,
            "needs_yes": count > LARGE_EXPERIMENT}
    if args.json:
        print(json.dumps(info))
        return 0
    print(f"{spec.name}: {count:,} trials (spec hash {spec.hash})")
    if count > LARGE_EXPERIMENT:
        print(f"  note: more than {LARGE_EXPERIMENT:,} trials; 'experiment run' asks for --yes")
    print("\n".join(show_lines(info)))
    return 0


def _report(args: argparse.Namespace) -> int:
    from graspsim.experiments.report import write_report

    out = _folder_arg(args.output, "-o/--output")
    results = Path(args.results)
    _check_results_folder(results)
    _clear_stale_lock(out)
    with _readable_results(results):
        report = write_report(results, out, rrd_failures=args.rrd_failures, force=args.force)
    if args.json:
        print(json.dumps(report.to_dict()))
    else:
        print(report.summary_text())
    return 0
