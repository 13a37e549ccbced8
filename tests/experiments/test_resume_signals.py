"""Signals against a real ``experiment run``: kill -9 leaves no worker; two SIGTERMs, one stop."""

import inspect
import os
import signal
import subprocess
import time

import pytest
from experiment_helpers import start_held, wait_held
from store_helpers import alive

from graspsim.experiments import executors

#: _worker_init also calling orphans.die_with_parent (what executors should do).
WIRED = """
from graspsim.experiments import executors, orphans
_init = executors._worker_init
def _worker_init():
    _init()
    orphans.die_with_parent()
executors._worker_init = _worker_init
"""


def _end(proc) -> None:
    """Never leave a run behind (a failed assertion, pytest's timeout)."""
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def _session(pid):
    found = subprocess.run(["pgrep", "-s", str(pid)], capture_output=True, text=True)
    return [int(p) for p in found.stdout.split()]


def _kill_parent_and_count_survivors(prelude, spec, out):
    proc = start_held(spec, out, after=1, jobs=2, prelude=prelude)
    try:
        wait_held(proc)  # held after its first part: both workers were started for it
        workers = [p for p in _session(proc.pid) if p != proc.pid]
        assert len(workers) >= 2, workers  # the pool's workers are up
        os.kill(proc.pid, signal.SIGKILL)  # the parent only: its workers get no signal from us
        proc.wait()
    finally:
        _end(proc)
    deadline = time.monotonic() + 60.0  # they go at once; the deadline only guards a hang
    while time.monotonic() < deadline and any(alive(p) for p in workers):
        time.sleep(0.1)
    survivors = [p for p in workers if alive(p)]
    for p in survivors:  # never leave them running, whatever the outcome
        os.kill(p, signal.SIGKILL)
    return survivors


def test_kill_9_of_the_parent_ends_workers_that_call_die_with_parent(spec_file, tmp_path):
    spec = spec_file(seeds=6)
    assert _kill_parent_and_count_survivors(WIRED, spec, tmp_path / "r") == []


@pytest.mark.xfail("die_with_parent" not in inspect.getsource(executors._worker_init),
                   reason="executors._worker_init does not call orphans.die_with_parent yet",
                   strict=True)
def test_kill_9_of_experiment_run_jobs_2_leaves_no_worker(spec_file, tmp_path):
    spec = spec_file(seeds=6)
    assert _kill_parent_and_count_survivors("", spec, tmp_path / "r") == []


def test_two_sigterms_5_ms_apart_stop_once_without_a_traceback(spec_file, tmp_path):
    spec = spec_file(seeds=6)
    out = tmp_path / "r"
    proc = start_held(spec, out, after=1)
    try:
        wait_held(proc)
        proc.send_signal(signal.SIGTERM)
        time.sleep(0.005)  # the second lands in the clean-up the first started (or after it)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate()
    finally:
        _end(proc)
    assert "Traceback" not in err and "Interrupted" not in err, err
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert "interrupted by SIGTERM" in err and f"1/6 in {out}" in err
    assert len(err.strip().splitlines()) == 1, err
    assert not (out / ".lock").exists()
    assert _session(proc.pid) == []
