"""Crash safety with real processes: kill -9 loses only trials in flight; a re-run finishes."""

import os
import signal
import subprocess
import sys
import time

import pyarrow.parquet as pq
from experiment_helpers import stable

from graspsim.experiments.runner import run_experiment
from graspsim.experiments.spec import expand, load_experiment
from graspsim.experiments.store import read_results


def _start(spec, out):
    cmd = [sys.executable, "-m", "graspsim", "experiment", "run", str(spec), "-o", str(out),
           "--jobs", "1", "--chunk", "1", "--quiet"]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def _wait_for_parts(proc, out, n, timeout=240.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if len(list(out.glob("part-*.parquet"))) >= n:
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    raise AssertionError(f"no {n} parts within {timeout} s")


def test_kill_9_then_rerun_finishes_without_redoing_stored_trials(spec_file, tmp_path):
    spec = spec_file(seeds=5)
    out = tmp_path / "r"
    proc = _start(spec, out)
    _wait_for_parts(proc, out, 2)
    os.killpg(proc.pid, signal.SIGKILL)  # the run and its worker, no chance to clean up
    proc.wait()
    assert proc.returncode == -signal.SIGKILL
    kept = {p.name: pq.read_table(p) for p in out.glob("part-*.parquet")}
    assert 2 <= len(kept) < 5
    assert (out / ".lock").exists()  # left behind by the killed writer: a stale lock
    summary = run_experiment(load_experiment(spec), out, quiet=True)
    assert summary.skipped == len(kept) and summary.ran == 5 - len(kept)
    for name, table in kept.items():  # stored trials were not run again
        assert pq.read_table(out / name).equals(table)
    frame = read_results(out)
    assert sorted(frame["key"]) == sorted(k.id for k in expand(load_experiment(spec)))
    assert (frame["status"] == "ok").all() and not (out / ".lock").exists()
    # and the resumed results are those of one uninterrupted run
    run_experiment(load_experiment(spec), tmp_path / "whole", quiet=True)
    assert stable(frame).equals(stable(read_results(tmp_path / "whole")))


def test_sigterm_ends_cleanly_and_says_what_was_kept(spec_file, tmp_path):
    spec = spec_file(seeds=5)
    out = tmp_path / "r"
    proc = _start(spec, out)
    _wait_for_parts(proc, out, 1)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGTERM
    stored = len(read_results(out))
    assert "interrupted by SIGTERM" in err and f"{stored}/5 in {out}" in err
    assert "run the same command again" in err
    assert not (out / ".lock").exists()
    children = subprocess.run(["pgrep", "-s", str(proc.pid)], capture_output=True, text=True)
    assert children.stdout.strip() == ""  # no worker left running
