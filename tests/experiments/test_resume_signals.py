"""Signals against a real ``experiment run``: kill -9 leaves no worker; two SIGTERMs, one stop."""

import inspect
import os
import signal
import subprocess
import sys
import time

import pytest
from store_helpers import alive

from graspsim.experiments import executors

#: The CLI with _worker_init also calling orphans.die_with_parent (what executors should do).
WIRED = """
import sys
from graspsim.experiments import executors, orphans
_init = executors._worker_init
def _worker_init():
    _init()
    orphans.die_with_parent()
executors._worker_init = _worker_init
from graspsim.cli import main
sys.exit(main(sys.argv[1:]))
"""
PLAIN = "import sys; from graspsim.cli import main; sys.exit(main(sys.argv[1:]))"


def _start(code, spec, out, jobs):
    cmd = [sys.executable, "-c", code, "experiment", "run", str(spec), "-o", str(out),
           "--jobs", str(jobs), "--chunk", "1", "--quiet"]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def _wait_for_part(proc, out, timeout=240.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if list(out.glob("part-*.parquet")):
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    raise AssertionError("no part within the timeout")


def _session(pid):
    found = subprocess.run(["pgrep", "-s", str(pid)], capture_output=True, text=True)
    return [int(p) for p in found.stdout.split()]


def _kill_parent_and_count_survivors(code, spec, out):
    proc = _start(code, spec, out, jobs=2)
    _wait_for_part(proc, out)
    workers = [p for p in _session(proc.pid) if p != proc.pid]
    assert len(workers) >= 2, workers  # the pool's workers are up
    os.kill(proc.pid, signal.SIGKILL)  # the parent only: its workers get no signal from us
    proc.wait()
    deadline = time.monotonic() + 15.0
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
    assert _kill_parent_and_count_survivors(PLAIN, spec, tmp_path / "r") == []


def test_two_sigterms_5_ms_apart_stop_once_without_a_traceback(spec_file, tmp_path):
    spec = spec_file(seeds=6)
    out = tmp_path / "r"
    proc = _start(PLAIN, spec, out, jobs=1)
    _wait_for_part(proc, out)
    proc.send_signal(signal.SIGTERM)
    time.sleep(0.005)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert "Traceback" not in err and "Interrupted" not in err, err
    assert proc.returncode in (128 + signal.SIGTERM, 130), err
    assert len(err.strip().splitlines()) == 1, err
    assert not (out / ".lock").exists()
    assert _session(proc.pid) == []
