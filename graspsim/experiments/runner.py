"""Run an experiment into a results folder: skip stored keys, commit each finished chunk.

A stored trial is reused when its key is in the spec and its inputs (``inputs_hash``: the
hand, object and plan files and the graspsim version) are unchanged, so a grown spec (more
seeds, objects, hands or sweep values) runs only its new keys. A stored trial whose inputs
changed is refused in one line naming the files, unless ``rerun_changed`` (``--rerun-changed``)
re-runs exactly those. Failed rows are retried on every run.

SIGINT, SIGTERM and SIGHUP stop the run cleanly: the workers are ended, every finished chunk
is already committed, the lock is released and the summary says what was kept. Further
signals during that cleanup are ignored, so it always finishes.
"""

from __future__ import annotations

import signal
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from graspsim import __version__
from graspsim.errors import GraspSimError
from graspsim.experiments.executors import make_chunks, make_executor
from graspsim.experiments.inputs import Fingerprints, experiment_hash
from graspsim.experiments.planning import plan_chunks
from graspsim.experiments.spec import ExperimentSpec, expand, trial_count
from graspsim.experiments.store import PLANS_DIR, ResultsStore, schema

#: Trials above which a run asks for --yes (a typo in seeds or a sweep is caught first).
LARGE_EXPERIMENT = 100_000
#: How many changed files a refusal names before "and N more".
_NAMED_FILES = 3


class Interrupted(Exception):
    """A stop signal arrived while the experiment ran."""

    def __init__(self, signum: int):
        self.signum = signum
        super().__init__(signal.Signals(signum).name)


@dataclass
class RunSummary:
    """What a run did."""

    folder: Path
    total: int  # trials of the experiment
    skipped: int  # already stored before this run
    ran: int  # stored by this run
    failed: int  # of those, failed rows
    seconds: float
    interrupted: str | None = None  # the signal's name
    planned: int = 0  # cases planned by this run (searching plan sources)
    plan_failed: int = 0  # of those, cases whose planning raised
    planning_s: float = 0.0
    retried: int = 0  # failed rows of earlier runs, run again
    changed: int = 0  # stored trials whose inputs changed, run again (rerun_changed)
    changed_files: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # what the store repaired

    @property
    def stored(self) -> int:
        """Trials in the folder now."""
        return self.skipped + self.ran

    @property
    def rate(self) -> float:
        """Trials per second of this run."""
        return self.ran / self.seconds if self.seconds > 0 else 0.0

    def text(self) -> str:
        """One line for the user."""
        head = (f"interrupted by {self.interrupted}: " if self.interrupted else "")
        plans = ""
        if self.planned:
            plans = (f"{self.planned} cases planned in {self.planning_s:.1f} s"
                     + (f" ({self.plan_failed} failed)" if self.plan_failed else "") + "; ")
        line = (f"{head}{plans}{self.ran} trials run ({self.failed} failed), {self.skipped} "
                f"already stored; {self.stored}/{self.total} in {self.folder} "
                f"({self.seconds:.1f} s, {self.rate:.2f} trials/s)")
        if self.retried:
            line += f"; {self.retried} failed trial(s) of earlier runs retried"
        if self.changed:
            line += (f"; {self.changed} re-run because their inputs changed "
                     f"({_names(self.changed_files)})")
        if self.stored < self.total:
            line += f"; run the same command again to finish the other {self.total - self.stored}"
        if self.failed:
            line += "; failed trials are retried on the next run"
        for note in self.notes:
            line += f"; note: {note}"
        return line


def _names(files: list[str]) -> str:
    more = len(files) - _NAMED_FILES
    return ", ".join(files[:_NAMED_FILES]) + (f" and {more} more" if more > 0 else "")


def manifest(spec: ExperimentSpec, fingerprints: Fingerprints | None = None,
             old: dict | None = None, keep: set[str] = frozenset()) -> dict:
    """The ``_experiment.json`` of a spec's results folder.

    With ``fingerprints``, ``inputs`` records this spec's input files plus those of the
    ``old`` manifest that stored rows (``keep``: their inputs hashes) still refer to.
    """
    data = {"name": spec.name, "spec_hash": spec.hash, "experiment_hash": experiment_hash(spec),
            "graspsim_version": __version__, "spec_file": str(spec.source),
            "spec": spec.to_dict(),
            "schema": [f.name for f in schema(tuple(spec.sweep), spec.engine_column)]}
    if fingerprints is not None:
        data["inputs"] = fingerprints.to_manifest((old or {}).get("inputs"), set(keep))
    return data


class _Progress:
    """Trials done, trials/s and ETA on stderr (tqdm), off when quiet or not a TTY."""

    def __init__(self, total: int, initial: int, quiet: bool, unit: str = "trial"):
        self.bar = None
        if not quiet and sys.stderr.isatty():
            from tqdm import tqdm

            tqdm.monitor_interval = 0  # no monitor thread: the pool forks its workers later
            self.bar = tqdm(total=total, initial=initial, unit=unit, dynamic_ncols=True,
                            smoothing=0.1, file=sys.stderr)

    def update(self, n: int, failed: int) -> None:
        if self.bar is not None:
            self.bar.update(n)
            if failed:
                self.bar.set_postfix(failed=failed)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _plan_cases(spec: ExperimentSpec, todo, out: Path, executor, summary: RunSummary,
                quiet: bool) -> None:
    """The planning phase: every case still to search, planned on the executor."""
    chunks = plan_chunks(spec, todo, out)
    if not chunks:
        return
    start = time.perf_counter()
    bar = _Progress(len(chunks), 0, quiet, unit="case")
    try:
        for _chunk, outcomes in executor.run(chunks):
            summary.planned += 1
            summary.plan_failed += sum(bool(o.get("error")) for o in outcomes)
            bar.update(1, summary.plan_failed)
    finally:
        bar.close()
        summary.planning_s = time.perf_counter() - start


def run_experiment(spec: ExperimentSpec, out: str | Path, jobs: int = 1, backend: str = "local",
                   address: str | None = None, force: bool = False, quiet: bool = False,
                   chunk_size: int = 10, handle_signals: bool = True,
                   rerun_changed: bool = False, large: bool = False) -> RunSummary:
    """Run every trial of ``spec`` not yet stored (unchanged) in ``out``; returns what was done.

    Stored failed rows are retried; stored trials whose inputs changed are refused unless
    ``rerun_changed``, which runs exactly those again. A spec of more than LARGE_EXPERIMENT
    trials is refused unless ``large`` (``--yes``).
    """
    count = trial_count(spec)
    if count > LARGE_EXPERIMENT and not large:
        raise GraspSimError(f"{spec.source}: {count:,} trials (more than {LARGE_EXPERIMENT:,}); "
                            f"check the spec, or pass --yes to run them")
    if jobs < 1:
        raise GraspSimError(f"--jobs: expected >= 1, got {jobs}")
    if chunk_size < 1:
        raise GraspSimError(f"--chunk: expected >= 1, got {chunk_size}")
    out = Path(out)
    keys = expand(spec)
    start = time.perf_counter()
    prints = Fingerprints(spec, keys)
    expected = prints.by_key
    store = ResultsStore(out, manifest(spec), tuple(spec.sweep),
                         spec.engine_column).open(force=force, expected=expected)
    summary = RunSummary(out, len(keys), 0, 0, 0, 0.0)
    try:
        _prepare(store, spec, prints, summary, rerun_changed)
    except BaseException:
        store.close()
        raise
    stopping: list[int] = []
    previous = {}

    def stop(signum, _frame):
        if stopping:  # already stopping: let the cleanup finish
            return
        stopping.append(signum)
        raise Interrupted(signum)

    if handle_signals and threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            previous[sig] = signal.signal(sig, stop)
    executor = progress = None
    stored_before = set(store.rows)
    try:
        todo = [k for k in keys if k.id not in store.rows]
        summary.skipped = len(keys) - len(todo)
        progress = _Progress(len(keys), summary.skipped, quiet)
        if todo:
            executor = make_executor(backend, jobs, address)
            _plan_cases(spec, todo, out, executor, summary, quiet)
            plans = out / PLANS_DIR
            for _chunk, rows in executor.run(make_chunks(spec, todo, chunk_size, plans)):
                for row in rows:
                    row["inputs_hash"] = expected.get(row["key"])
                store.commit(rows)
                failed = sum(r["status"] == "failed" for r in rows)
                summary.ran += len(rows)
                summary.failed += failed
                progress.update(len(rows), summary.failed)
    except Interrupted as exc:
        summary.interrupted = signal.Signals(exc.signum).name
        # the signal may land between a commit and the counting after it: what this run
        # kept is what the store now holds that it did not hold before
        new = [row for key, row in store.rows.items() if key not in stored_before]
        summary.ran, summary.failed = len(new), sum(r.status == "failed" for r in new)
    finally:
        stopping.append(0)  # from here on a signal no longer interrupts the cleanup
        try:
            if progress is not None:
                progress.close()
            if executor is not None:
                executor.close()
        finally:
            store.close()
            for sig, handler in previous.items():
                signal.signal(sig, handler)
        summary.seconds = time.perf_counter() - start
        summary.notes = list(dict.fromkeys(store.notes))
        if stopping[0] and summary.interrupted is None:
            summary.interrupted = signal.Signals(stopping[0]).name
    return summary


def _prepare(store: ResultsStore, spec: ExperimentSpec, prints: Fingerprints,
             summary: RunSummary, rerun_changed: bool) -> None:
    """Refuse changed inputs (or retire their rows), retire failed rows, write the manifest."""
    expected = prints.by_key
    changed = {k: r.inputs_hash for k, r in store.rows.items() if r.inputs_hash != expected[k]}
    old_inputs = (store.previous or {}).get("inputs", {})
    if changed:
        files = prints.changes(old_inputs, changed)
        if not rerun_changed:
            raise GraspSimError(
                f"{store.root}: {_names(files)} changed since {len(changed)} stored trial(s) "
                f"ran; re-run exactly those with --rerun-changed, or choose another output "
                f"folder")
        summary.changed, summary.changed_files = len(changed), files
    failed = {k for k, r in store.rows.items() if r.status == "failed" and k not in changed}
    summary.retried = len(failed)
    store.retire(set(changed) | failed)
    keep = {r.inputs_hash for r in store.rows.values()}
    store.write_manifest(manifest(spec, prints, store.previous, keep))
