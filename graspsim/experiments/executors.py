"""Running chunks of trials: a local process pool or Ray, behind one interface.

Work goes out in chunks of one (hand, object) pair, so a worker reuses the pair's World
(``TrialRunner`` keeps one per pair for the life of the worker process). A trial that raises
becomes a ``failed`` row inside its chunk. A worker that dies takes only its chunk with it:
the chunks in flight are split into single trials and re-run one at a time, and a trial
that kills its worker again is stored as a ``failed`` row.
"""

from __future__ import annotations

import os
import signal
import time
from collections import deque
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, replace

from graspsim.errors import GraspSimError
from graspsim.experiments.spec import TrialKey, trial_values
from graspsim.experiments.store import failed_row, not_supported_row, result_row
from graspsim.seeds import trial_seed

BACKENDS = ("local", "ray")
DIED = "the worker process died while running this trial (killed or crashed)"


@dataclass(frozen=True)
class Chunk:
    """Trials of one (hand, object) pair, with what a worker needs to run them."""

    hand: str  # what load_hand is given
    object: str  # what load_object is given
    keys: tuple[TrialKey, ...]
    trial: tuple[tuple[str, float], ...]  # fixed parameter values of the spec (``trial:``)
    context: tuple[tuple[str, str], ...]  # experiment name and spec hash
    plan: str = "rule"  # the spec's plan source (PLANS in experiments/spec.py)
    plans: str = ""  # the results folder's _plans/ (searched plans), for searching sources

    def split(self) -> list[Chunk]:
        """One chunk per trial."""
        return [replace(self, keys=(k,)) for k in self.keys]

    def died_rows(self, error: str) -> list[dict]:
        """The rows of this chunk when its worker died running it."""
        return [failed_row(k, trial_seed(k), dict(self.context), error) for k in self.keys]

    def run(self) -> list[dict]:
        """Run the chunk in this process (the worker's side)."""
        return run_chunk(self)


def make_chunks(spec, keys: Iterable[TrialKey], size: int = 10,
                plans: str | os.PathLike = "") -> list[Chunk]:
    """Group keys by (hand, object), in pieces of at most ``size`` trials (``plans``: the
    folder of the experiment's searched plans)."""
    if size < 1:
        raise GraspSimError(f"chunk size: expected >= 1, got {size}")
    groups: dict[tuple[str, str], list[TrialKey]] = {}
    for key in keys:
        groups.setdefault((key.hand, key.object), []).append(key)
    context = (("experiment", spec.name), ("spec_hash", spec.hash))
    trial = tuple(sorted(spec.trial.items()))
    chunks = []
    for (hand, obj), group in groups.items():
        for i in range(0, len(group), size):
            chunks.append(Chunk(spec.hands[hand], spec.objects[obj], tuple(group[i:i + size]),
                                trial, context, spec.plan, str(plans)))
    return chunks


# ---------------------------------------------------------------------- in the worker
_RUNNER = None


def _runner(plans: str):
    """This worker's TrialRunner (worlds and specs kept for the next chunk), reading the
    searched plans of ``plans`` (never searching: the planning phase wrote them)."""
    global _RUNNER
    from graspsim.sim.request import PlanBook, TrialRunner

    if _RUNNER is None or str(_RUNNER.book.folder or "") != plans:
        if _RUNNER is not None:
            _RUNNER.close()
        _RUNNER = TrialRunner(book=PlanBook(plans or None, search=False))
    return _RUNNER


def key_request(hand: str, obj: str, key: TrialKey, fixed: dict, plan: str):
    """The trial request of one experiment key (``hand``/``obj``: what the loaders get)."""
    from graspsim.sim.request import TrialRequest

    return TrialRequest.with_values(hand, obj, key.grasp_type, trial_seed(key),
                                    trial_values(fixed, key.params), plan=plan,
                                    engine=key.engine)


def run_key(runner, chunk: Chunk, key: TrialKey) -> dict:
    """Run one trial of a chunk through the runner (the trial request's door); always a row."""
    context, seed = dict(chunk.context), trial_seed(key)
    start = time.perf_counter()
    try:
        hand = runner.hand(chunk.hand)
        if key.grasp_type not in hand.grasps:
            return not_supported_row(key, seed, context)
        request = key_request(chunk.hand, chunk.object, key, dict(chunk.trial), chunk.plan)
        resolved = runner.resolve(request)
        result = runner.run(request, resolved=resolved)
    except Exception as exc:  # noqa: BLE001 - any error of one trial becomes its failed row
        runner.close()  # the world may be in any state: rebuild it for the next trial
        return failed_row(key, seed, context, f"{type(exc).__name__}: {exc}",
                          time.perf_counter() - start)
    replay = replace(request, plan=resolved.path or request.plan).replay_command()
    return result_row(key, seed, context, result, hand, time.perf_counter() - start,
                      runner.world(request).settings.timestep,
                      plan_file=resolved.path, replay=replay)


def run_chunk(chunk: Chunk) -> list[dict]:
    """Run every trial of a chunk in this process (worlds kept for the next chunk)."""
    runner = _runner(chunk.plans)
    try:
        runner.hand(chunk.hand), runner.object(chunk.object)
    except Exception as exc:  # noqa: BLE001 - a file that no longer loads fails its trials
        return [failed_row(k, trial_seed(k), dict(chunk.context), f"{type(exc).__name__}: {exc}")
                for k in chunk.keys]
    return [run_key(runner, chunk, key) for key in chunk.keys]


def _run(chunk) -> list[dict]:
    """What a pool worker or a Ray task runs: any chunk kind (trials, planning)."""
    return chunk.run()


def _worker_init() -> None:
    """Workers leave signals to the parent, which ends them, and die with it."""
    from graspsim.experiments.orphans import die_with_parent

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGHUP, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    die_with_parent()


# ---------------------------------------------------------------------- executors
class _Scheduler:
    """Keeps ``depth`` chunks in flight; on a lost worker re-runs its chunks trial by trial."""

    depth: int
    shared_fate: bool = False  # one lost worker loses every chunk in flight
    _suspected: set

    def _submit(self, chunk: Chunk):
        raise NotImplementedError

    def _wait(self, handles: list) -> list:
        raise NotImplementedError

    def _result(self, handle) -> list[dict]:
        """Rows of a finished handle; raises _WorkerLost when its worker died."""
        raise NotImplementedError

    def _recover(self) -> None:
        """Make the executor usable again after a lost worker."""

    def run(self, chunks: Iterable[Chunk]) -> Iterator[tuple[Chunk, list[dict]]]:
        """Yield (chunk, rows) as chunks finish, in any order."""
        pending = deque(chunks)
        suspects: deque[Chunk] = deque()
        inflight: dict = {}
        while pending or suspects or inflight:
            if not inflight and suspects:  # one at a time, so a death is attributed
                chunk = suspects.popleft()
                inflight[self._submit(chunk)] = chunk
            while pending and not suspects and len(inflight) < self.depth:
                chunk = pending.popleft()
                inflight[self._submit(chunk)] = chunk
            lost = []
            for handle in self._wait(list(inflight)):
                chunk = inflight.pop(handle)
                try:
                    rows = self._result(handle)
                except _WorkerLost:
                    lost.append(chunk)
                    continue
                yield chunk, rows
            if lost:
                if self.shared_fate:  # a broken pool fails everything in flight
                    lost += list(inflight.values())
                    inflight.clear()
                self._recover()
                for chunk in lost:
                    singles = chunk.split()
                    if singles == [chunk] and chunk in self._suspected:
                        yield chunk, chunk.died_rows(DIED)
                    else:
                        for single in singles:
                            self._suspected.add(single)
                            suspects.append(single)

    def close(self) -> None:
        """Stop the workers."""


class _WorkerLost(Exception):
    pass


class LocalPool(_Scheduler):
    """A local process pool of ``jobs`` workers (fork on Linux; worlds live in the workers)."""

    def __init__(self, jobs: int = 1):
        if jobs < 1:
            raise GraspSimError(f"--jobs: expected >= 1, got {jobs}")
        self.jobs = jobs
        self.depth = jobs + 1  # one queued chunk per pool keeps every worker busy
        self.shared_fate = True
        self._suspected: set[Chunk] = set()
        self._pool = None

    def _ensure(self):
        if self._pool is None:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor

            method = "fork" if "fork" in mp.get_all_start_methods() else "spawn"
            self._pool = ProcessPoolExecutor(self.jobs, mp_context=mp.get_context(method),
                                             initializer=_worker_init)
        return self._pool

    def _submit(self, chunk):
        return self._ensure().submit(_run, chunk)

    def _wait(self, handles):
        from concurrent.futures import FIRST_COMPLETED, wait

        done, _ = wait(handles, return_when=FIRST_COMPLETED)
        return list(done)

    def _result(self, handle):
        from concurrent.futures.process import BrokenProcessPool

        try:
            return handle.result()
        except BrokenProcessPool:
            raise _WorkerLost from None

    def _recover(self):
        self.close()

    def close(self) -> None:
        """Stop the workers now (in-flight chunks are abandoned)."""
        pool, self._pool = self._pool, None
        if pool is None:
            return
        processes = list(getattr(pool, "_processes", {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for p in processes:
            if p.is_alive():
                p.terminate()
        for p in processes:
            p.join(timeout=5)


class RayExecutor(_Scheduler):
    """The same chunks as Ray tasks, on a local Ray instance or the cluster at ``address``."""

    def __init__(self, jobs: int = 1, address: str | None = None):
        # a local Ray needs no token auth; the setting is read when ray is first imported
        os.environ.setdefault("RAY_AUTH_MODE", "disabled")
        try:
            import ray
        except ImportError:
            raise GraspSimError("--backend ray needs ray: pip install 'graspsim[ray]'") from None
        if jobs < 1:
            raise GraspSimError(f"--jobs: expected >= 1, got {jobs}")
        self._ray = ray
        self._started = False
        if not ray.is_initialized():
            if address:
                ray.init(address=address, log_to_driver=False)
            else:
                ray.init(num_cpus=jobs, include_dashboard=False, log_to_driver=False)
            self._started = True
        self.jobs = jobs
        self.depth = jobs + 1
        self._suspected: set[Chunk] = set()
        self._task = ray.remote(max_retries=0, num_cpus=1)(_run)

    def _submit(self, chunk):
        return self._task.remote(chunk)

    def _wait(self, handles):
        done, _ = self._ray.wait(handles, num_returns=1)
        return done

    def _result(self, handle):
        exc = self._ray.exceptions
        try:
            return self._ray.get(handle)
        except (exc.WorkerCrashedError, exc.RayTaskError, exc.NodeDiedError) as err:
            if isinstance(err, exc.RayTaskError) and not isinstance(
                    getattr(err, "cause", None), (SystemExit, MemoryError)):
                raise
            raise _WorkerLost from None

    def close(self) -> None:
        """Shut Ray down if this executor started it."""
        if self._started and self._ray.is_initialized():
            self._ray.shutdown()
        self._started = False


def make_executor(backend: str = "local", jobs: int = 1, address: str | None = None):
    """The executor for ``--backend`` (local process pool or Ray)."""
    if backend == "local":
        if address:
            raise GraspSimError("--address applies to --backend ray only")
        return LocalPool(jobs)
    if backend == "ray":
        return RayExecutor(jobs, address)
    raise GraspSimError(f"--backend: expected one of {', '.join(BACKENDS)}, got {backend!r}")
