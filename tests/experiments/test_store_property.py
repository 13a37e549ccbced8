"""Property: whatever happens to a results folder, it ends equal to a clean run or refuses.

Random interleavings of kill -9, SIGTERM (at once or after the first part), resume, an edited
input and a foreign part on a tiny spec (1 hand, 1 object, 2 seeds). After each step a resume
either refuses in one line naming the cause (the edited file or the foreign part) or leaves
the folder's rows equal to those of a clean run of the spec with the inputs as they are then;
after the remedies (move the foreign part out, --rerun-changed) rows and report equal a clean
run's.
"""

import os
import shutil
import signal
import subprocess
import sys
import time

import pytest
from experiment_helpers import stable, write_spec
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from store_helpers import hand_copy, weaken

from graspsim.cli import main
from graspsim.experiments.report import write_report
from graspsim.experiments.runner import run_experiment
from graspsim.experiments.spec import load_experiment
from graspsim.experiments.store import read_results

STEPS = ("kill9", "sigterm", "resume", "edit", "foreign")


class Lab:
    """A tiny experiment over a hand folder that the steps edit, with clean references."""

    def __init__(self, root):
        self.root = root
        self.hand = hand_copy(root)
        self.original = (self.hand / "hand.yaml").read_text()
        self.spec = write_spec(root, hands=[str(self.hand)], seeds=2)
        (root / "other").mkdir()
        other = write_spec(root / "other", seeds=2, trial={"accel": 200.0})
        run_experiment(load_experiment(other), root / "other" / "r", quiet=True)
        self.foreign_part = sorted((root / "other" / "r").glob("part-*.parquet"))[0]
        self.clean = {}
        for edited in (False, True):
            self.set_edited(edited)
            out = root / f"clean-{edited}"
            run_experiment(load_experiment(self.spec), out, quiet=True)
            self.clean[edited] = (stable(read_results(out)), self.report(out))
        self.set_edited(False)

    def set_edited(self, edited: bool) -> None:
        (self.hand / "hand.yaml").write_text(self.original)
        if edited:
            weaken(self.hand)
        self.edited = edited

    def report(self, folder):
        out = self.root / "reports" / f"{folder.name}-{time.monotonic_ns()}"
        data = write_report(folder, out).to_dict()
        return {k: data[k] for k in ("name", "by_hand_type", "ranking")}

    def start(self, out):
        cmd = [sys.executable, "-m", "graspsim", "experiment", "run", str(self.spec), "-o",
               str(out), "--jobs", "1", "--chunk", "1", "--quiet"]
        return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                start_new_session=True)


def _interrupt(lab, out, sig, after_part):
    """Start a run, signal it (at once, or after its first part lands), wait for it."""
    proc = lab.start(out)
    deadline = time.monotonic() + 240.0
    while after_part and proc.poll() is None and time.monotonic() < deadline:
        if list(out.glob("part-*.parquet")):
            break
        time.sleep(0.02)
    if proc.poll() is None:
        os.killpg(proc.pid, sig)
    _, err = proc.communicate(timeout=240)
    return proc.returncode, err


def _resume(lab, out, capsys, rerun_changed=False):
    """Run to the end in this process; returns the refusal line, or None when it finished."""
    capsys.readouterr()
    argv = ["experiment", "run", str(lab.spec), "-o", str(out), "--quiet"]
    if rerun_changed:
        summary = run_experiment(load_experiment(lab.spec), out, quiet=True, rerun_changed=True)
        assert summary.stored == summary.total
        return None
    rc = main(argv)
    err = capsys.readouterr().err
    if rc == 0:
        return None
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    return err.strip()


def _equals_clean(lab, out, report=False):
    frame, clean_report = lab.clean[lab.edited]
    assert stable(read_results(out)).equals(frame)
    if report:  # the report is a function of the rows: compared once, at the end
        assert lab.report(out) == clean_report


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    return Lab(tmp_path_factory.mktemp("lab"))


@settings(max_examples=10, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(steps=st.lists(st.tuples(st.sampled_from(STEPS), st.booleans()), min_size=1,
                      max_size=4))
def test_any_interleaving_ends_equal_to_a_clean_run_or_refuses_in_one_line(lab, steps, capsys):
    out = lab.root / f"r-{time.monotonic_ns()}"
    lab.set_edited(False)
    foreign = None
    for step, after_part in steps:
        if step in ("kill9", "sigterm"):
            sig = signal.SIGKILL if step == "kill9" else signal.SIGTERM
            rc, err = _interrupt(lab, out, sig, after_part)
            assert "Traceback" not in err, err
            # -SIGTERM: the signal came while Python started, before any handler
            assert rc in (0, 2, -sig, 128 + signal.SIGTERM, 130), (rc, err)
        elif step == "edit":
            lab.set_edited(not lab.edited)
        elif step == "foreign" and out.is_dir() and foreign is None:
            foreign = out / "part-000099-1.parquet"
            shutil.copy(lab.foreign_part, foreign)
        line = _resume(lab, out, capsys)
        if line is None:
            assert foreign is None
            _equals_clean(lab, out)
        elif foreign is not None:
            assert str(foreign) in line
        else:
            assert str(lab.hand / "hand.yaml") in line and "--rerun-changed" in line
    # the remedies: move the foreign part out, re-run what changed; then equal to a clean run
    if foreign is not None:
        foreign.unlink()
    _resume(lab, out, capsys, rerun_changed=True)
    _equals_clean(lab, out, report=True)
    lab.set_edited(False)
