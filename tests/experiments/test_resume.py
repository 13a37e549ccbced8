"""Crash safety with real processes: kill -9 loses only trials in flight; a re-run finishes.

The runs are held after a known number of committed parts (experiment_helpers.HELD) and
signalled then, so the outcome does not depend on how fast the machine runs the trials.
"""

import os
import signal
import subprocess

import pyarrow.parquet as pq
from experiment_helpers import stable, start_held, wait_held

from graspsim.experiments.runner import run_experiment
from graspsim.experiments.spec import expand, load_experiment
from graspsim.experiments.store import read_results


def _end(proc) -> None:
    """Never leave a run behind (a failed assertion, pytest's timeout)."""
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def test_kill_9_then_rerun_finishes_without_redoing_stored_trials(spec_file, tmp_path):
    spec = spec_file(seeds=5)
    out = tmp_path / "r"
    proc = start_held(spec, out, after=2)
    try:
        wait_held(proc)
        os.killpg(proc.pid, signal.SIGKILL)  # the run and its worker, no chance to clean up
        proc.wait()
    finally:
        _end(proc)
    assert proc.returncode == -signal.SIGKILL
    kept = {p.name: pq.read_table(p) for p in out.glob("part-*.parquet")}
    assert len(kept) == 2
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
    proc = start_held(spec, out, after=1)
    try:
        wait_held(proc)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate()
    finally:
        _end(proc)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert len(read_results(out)) == 1  # the committed part; the chunks in flight are not
    assert "interrupted by SIGTERM" in err and f"1/5 in {out}" in err
    assert "run the same command again to finish the other 4" in err
    assert not (out / ".lock").exists()
    children = subprocess.run(["pgrep", "-s", str(proc.pid)], capture_output=True, text=True)
    assert children.stdout.strip() == ""  # no worker left running
