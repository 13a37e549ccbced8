"""Run an experiment into a results folder: skip stored keys, commit each finished chunk.

SIGINT, SIGTERM and SIGHUP stop the run cleanly: the workers are ended, every finished chunk
is already committed, the lock is released and the summary says what was kept.
"""

from __future__ import annotations

import signal
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from graspsim import __version__
from graspsim.errors import GraspSimError
from graspsim.experiments.executors import make_chunks, make_executor
from graspsim.experiments.planning import PLANS_DIR, plan_chunks
from graspsim.experiments.spec import ExperimentSpec, expand
from graspsim.experiments.store import ResultsStore, schema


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
        if self.stored < self.total:
            line += f"; run the same command again to finish the other {self.total - self.stored}"
        return line


def manifest(spec: ExperimentSpec) -> dict:
    """The ``_experiment.json`` of a spec's results folder."""
    return {"name": spec.name, "spec_hash": spec.hash, "graspsim_version": __version__,
            "spec_file": str(spec.source), "spec": spec.to_dict(),
            "schema": [f.name for f in schema(tuple(spec.sweep))]}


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
                   chunk_size: int = 10, handle_signals: bool = True) -> RunSummary:
    """Run every trial of ``spec`` not yet stored in ``out``; returns what was done."""
    if jobs < 1:
        raise GraspSimError(f"--jobs: expected >= 1, got {jobs}")
    if chunk_size < 1:
        raise GraspSimError(f"--chunk: expected >= 1, got {chunk_size}")
    out = Path(out)
    keys = expand(spec)
    start = time.perf_counter()
    store = ResultsStore(out, manifest(spec), tuple(spec.sweep)).open(force=force)
    summary = RunSummary(out, len(keys), 0, 0, 0, 0.0)
    previous = {}

    def stop(signum, _frame):
        raise Interrupted(signum)

    if handle_signals and threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            previous[sig] = signal.signal(sig, stop)
    executor = progress = None
    try:
        stored = store.stored_keys()
        todo = [k for k in keys if k.id not in stored]
        summary.skipped = len(keys) - len(todo)
        progress = _Progress(len(keys), summary.skipped, quiet)
        if todo:
            executor = make_executor(backend, jobs, address)
            _plan_cases(spec, todo, out, executor, summary, quiet)
            plans = out / PLANS_DIR
            for _chunk, rows in executor.run(make_chunks(spec, todo, chunk_size, plans)):
                store.commit(rows)
                failed = sum(r["status"] == "failed" for r in rows)
                summary.ran += len(rows)
                summary.failed += failed
                progress.update(len(rows), summary.failed)
    except Interrupted as exc:
        summary.interrupted = signal.Signals(exc.signum).name
    finally:
        for sig, handler in previous.items():  # a second signal during cleanup is not caught
            signal.signal(sig, handler)
        if progress is not None:
            progress.close()
        if executor is not None:
            executor.close()
        store.close()
        summary.seconds = time.perf_counter() - start
    return summary
