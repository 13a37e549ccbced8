"""Never lose or corrupt data: overwrite refusal, one writer per output, real signals."""

from __future__ import annotations

import csv
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from graspsim.cli import main
from graspsim.glove.recording_io import read_recording
from graspsim.pipeline.report import RESULT_COLUMNS, ResultsWriter
from graspsim.safety import OutputError, claim_output

GRASPSIM = [sys.executable, "-m", "graspsim"]
RERUN = Path(sys.executable).parent / "rerun"
#: ``python -c`` code: the CLI with ``module`` ``Class.method`` held after N calls (at the
#: start of the next call, "held" is flushed on stdout, then a sleep the test's signal
#: interrupts), so a test synchronised on that line signals a command that cannot have
#: finished, however loaded the machine is. Arguments: module, Class.method, N, then the
#: graspsim command line.
HELD = """
import importlib, sys, time
module, attr, after = sys.argv[1], sys.argv[2], int(sys.argv[3])
owner, name = attr.split(".")
cls = getattr(importlib.import_module(module), owner)
real, calls = getattr(cls, name), [0]
def held(self, *args, **kwargs):
    if calls[0] == after:
        print("held", flush=True)
        while True:
            time.sleep(0.05)
    calls[0] += 1
    return real(self, *args, **kwargs)
setattr(cls, name, held)
from graspsim.cli import main
sys.exit(main(sys.argv[4:]))
"""


def _held(where: str, after: int, argv: list[str]) -> subprocess.Popen:
    module, attr = where.split(":")
    return subprocess.Popen([sys.executable, "-c", HELD, module, attr, str(after), *argv],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_held(proc: subprocess.Popen) -> None:
    """Block until the held command says so (pytest's timeout guards a hang)."""
    line = proc.stdout.readline()
    if line.strip() != "held":
        _, err = proc.communicate()
        raise AssertionError(f"ended (rc {proc.returncode}) before it was held: {line}{err}")


def _wait_for(predicate, proc: subprocess.Popen, what: str, limit_s: float = 240.0) -> None:
    """Poll until ``predicate()``; fail (not hang) if the process ends first or never gets there."""
    deadline = time.monotonic() + limit_s
    while not predicate():
        if proc.poll() is not None:
            raise AssertionError(f"process ended (rc {proc.returncode}) before {what}: "
                                 f"{proc.stderr.read()}")
        if time.monotonic() > deadline:
            proc.kill()
            raise AssertionError(f"never reached: {what}")
        time.sleep(0.05)


def _rows(path: Path) -> list[dict]:
    if not path.exists():
        return []
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


# ------------------------------------------------------------------ overwrite and locks
def test_existing_file_refused_unless_forced(tmp_path):
    out = tmp_path / "r.csv"
    out.write_text("precious\n")
    with pytest.raises(OutputError, match=r"r\.csv: already exists \(use --force"):
        with claim_output(out):
            pass
    assert out.read_text() == "precious\n"
    with claim_output(out, force=True) as p:
        p.write_text("new\n")
    assert out.read_text() == "new\n" and not (tmp_path / "r.csv.lock").exists()


def test_bad_output_paths(tmp_path):
    with pytest.raises(OutputError, match="is a folder"):
        with claim_output(tmp_path):
            pass
    with pytest.raises(OutputError, match="does not exist"):
        with claim_output(tmp_path / "missing" / "x.csv"):
            pass
    with pytest.raises(OutputError, match="is a file"):
        (tmp_path / "f").write_text("")
        with claim_output(tmp_path / "f", folder=True):
            pass


def test_a_second_writer_fails_at_once(tmp_path):
    out = tmp_path / "demo"
    with claim_output(out, folder=True, outputs=("results.csv",)):
        with pytest.raises(OutputError, match=r"another graspsim \(pid \d+\) is writing it"):
            with claim_output(out, folder=True, force=True):
                pass
    with claim_output(out, folder=True, outputs=("results.csv",)):  # free again
        pass


def test_folder_outputs_refused_unless_forced(tmp_path, capsys):
    out = tmp_path / "model"
    out.mkdir()
    (out / "manifest.json").write_text("{}")
    code = main(["classify", "train", "--data", str(tmp_path), "--model", "gmm", "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "manifest.json: already exists" in err
    assert (out / "manifest.json").read_text() == "{}"


def test_results_append_with_the_header_once(tmp_path):
    path = tmp_path / "results.csv"
    for _ in range(2):
        with ResultsWriter(path, append=True) as w:
            assert w.rows == 0
    text = path.read_text()
    assert text.count(RESULT_COLUMNS[0]) == 1 and len(text.splitlines()) == 1
    with ResultsWriter(path, append=True) as w:
        w._writer.writerow({c: "x" for c in RESULT_COLUMNS})
    assert len(_rows(path)) == 1
    other = tmp_path / "other.csv"
    other.write_text("a,b\n1,2\n")
    with pytest.raises(Exception, match="cannot append"):
        ResultsWriter(other, append=True)
    assert other.read_text() == "a,b\n1,2\n"


def test_cli_numbers_refused_in_one_line(capsys):
    for argv in (["glove", "record", "--port", "x", "--frames", "0", "-o", "x.csv"],
                 ["glove", "record", "--port", "x", "--frames", "-5", "-o", "x.csv"],
                 ["glove", "record", "--port", "x", "--seconds", "nan", "-o", "x.csv"],
                 ["glove", "record", "--port", "x", "--seconds", "-1", "-o", "x.csv"],
                 ["glove", "record", "--port", "x", "--frames", "5", "--timeout", "-1",
                  "-o", "x.csv"],
                 ["glove", "record", "--port", "x", "--frames", "5", "--rate", "nan",
                  "-o", "x.csv"]):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        err = capsys.readouterr().err
        assert exc.value.code == 2 and err.count("\n") == 1, (argv, err)
        assert "error: argument" in err and "Traceback" not in err


# ------------------------------------------------------------------ real signals
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP])
def test_demo_killed_keeps_results_and_a_valid_rrd(tmp_path, sig):
    out = tmp_path / "demo"
    # held after its first results row: the signal lands in a demo that has not finished
    proc = _held("graspsim.pipeline.report:ResultsWriter.on_trial", 1,
                 ["demo", "--out", str(out), "--hands", "bh3", "--per-type", "3", "--quiet"])
    try:
        # a second writer on the same folder fails at once, and says why
        _wait_for(lambda: (out / ".graspsim.lock").exists(), proc, "the output lock")
        second = subprocess.run([*GRASPSIM, "demo", "--out", str(out), "--force", "--quiet"],
                                capture_output=True, text=True, timeout=120)
        assert second.returncode == 2 and "is writing it" in second.stderr
        assert second.stderr.count("\n") == 1
        _wait_held(proc)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 128 + int(sig), err  # SIGTERM 143, SIGHUP 129, as documented
    name = signal.Signals(sig).name
    rows = _rows(out / "results.csv")
    assert f"interrupted ({name}); kept " in err and f"({len(rows)} row(s))" in err
    assert "demo.rrd finalised" in err and "Traceback" not in err
    assert all(r["hand"] == "bh3" for r in rows) and b"\0" not in (out / "results.csv").read_bytes()
    verify = subprocess.run([str(RERUN), "rrd", "verify", str(out / "demo.rrd")],
                            capture_output=True, text=True, timeout=120)
    assert verify.returncode == 0, verify.stderr
    assert not (out / ".graspsim.lock").exists()


def test_record_killed_keeps_every_frame(tmp_path):
    emu = subprocess.Popen([*GRASPSIM, "glove", "emulate", "--rate", "100", "--sensors", "18",
                            "--seed", "2"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True)
    try:
        port = emu.stdout.readline().strip()
        out = tmp_path / "take1.csv"
        rec = subprocess.Popen([*GRASPSIM, "glove", "record", "--port", port, "--seconds", "600",
                                "-o", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True)
        def rows() -> int:  # data rows on disk now (after the comment lines and the header)
            if not out.exists():
                return 0
            text = [ln for ln in out.read_text().splitlines() if not ln.startswith("#")]
            return max(0, len(text) - 1)

        _wait_for(lambda: rows() > 25, rec, "25 recorded frames")
        before = rows()  # every one of them was on disk before the signal (flushed per frame)
        rec.send_signal(signal.SIGTERM)
        _, err = rec.communicate(timeout=60)
        assert rec.returncode == 143, err
        recording = read_recording(out)
        assert f"interrupted (SIGTERM); kept {len(recording)} frames in {out}" in err
        assert len(recording) >= before > 25
        # the take is never overwritten by a second record
        again = subprocess.run([*GRASPSIM, "glove", "record", "--port", port, "--frames", "5",
                                "-o", str(out)], capture_output=True, text=True, timeout=60)
        assert again.returncode == 2 and "already exists (use --force" in again.stderr
        assert len(read_recording(out)) == len(recording)
    finally:
        emu.terminate()
        emu.wait(timeout=10)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT, signal.SIGHUP])
def test_a_signal_while_outputs_close_is_held_until_they_are_closed(sig):
    """Ctrl-C (SIGINT), SIGTERM or SIGHUP while outputs close is noted, not raised."""
    import os

    from graspsim.safety import interrupt_signals, interrupts_deferred, signal_name

    with interrupt_signals():
        before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            with interrupts_deferred() as late:
                os.kill(os.getpid(), sig)  # delivered here: noted, not raised
                os.kill(os.getpid(), signal.SIGHUP)  # a second one changes nothing
                closed = True
        except KeyboardInterrupt:  # a failure of this test, not a Ctrl-C of pytest
            pytest.fail(f"{signal.Signals(sig).name} was raised while the outputs closed")
        assert closed and len(late) == 1 and signal_name(late[0]) == signal.Signals(sig).name
        assert isinstance(late[0], KeyboardInterrupt)
        # the handlers are back
        assert {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)} == before


# ------------------------------------------------------------------ issue 22
def test_a_second_signal_cannot_cut_the_clean_up_short():
    import os

    from graspsim.safety import interrupt_signals, signal_name

    cleaned = []
    with interrupt_signals():
        with pytest.raises(KeyboardInterrupt) as first:
            try:
                os.kill(os.getpid(), signal.SIGTERM)
                time.sleep(1)  # the signal is raised here
            finally:
                os.kill(os.getpid(), signal.SIGTERM)  # sent twice: ignored, the clean-up runs
                os.kill(os.getpid(), signal.SIGHUP)
                cleaned.append(True)
    assert cleaned == [True] and signal_name(first.value) == "SIGTERM"
    with interrupt_signals():  # a new command (block) takes the next signal again
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGHUP)
            time.sleep(1)


def test_exit_codes_are_128_plus_the_signal():
    from graspsim.safety import Interrupted, exit_code

    assert exit_code(KeyboardInterrupt()) == 130
    assert exit_code(Interrupted("kept", "SIGTERM")) == 143
    assert exit_code(Interrupted("", "SIGHUP")) == 129


def test_two_sigterms_5_ms_apart_leave_no_lock_and_no_traceback(tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text("name: sig\nhands: [bh3]\nobjects: [can_66]\ngrasp_types: [cylindrical]\n"
                    "seeds: 40\n")
    out = tmp_path / "res"
    # held after its first committed chunk, inside the run (not while the folder opens)
    proc = _held("graspsim.experiments.store:ResultsStore.commit", 1,
                 ["experiment", "run", str(spec), "-o", str(out), "--quiet"])
    try:
        _wait_held(proc)
        proc.send_signal(signal.SIGTERM)
        time.sleep(0.005)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 143, err
    assert "Traceback" not in err and "interrupted by SIGTERM" in err, err
    assert "run the same command again" in err  # stopped before the end: the rest is to run
    assert not (out / ".lock").exists()


def test_a_folder_the_system_refuses_is_one_output_error(tmp_path, monkeypatch):
    import builtins

    real_open = builtins.open

    def read_only(path, mode="r", *args, **kwargs):
        if str(path).endswith(".lock"):
            raise OSError(30, "Read-only file system", str(path))
        return real_open(path, mode, *args, **kwargs)

    monkeypatch.setattr(builtins, "open", read_only)
    with pytest.raises(OutputError, match="cannot write here .Read-only file system"):
        with claim_output(tmp_path / "x.png"):
            pass


def test_an_empty_lock_left_by_a_killed_writer_is_stale(tmp_path):
    import os

    from graspsim.safety import remove_stale_empty_lock

    lock = tmp_path / ".lock"
    lock.write_text("")
    assert not remove_stale_empty_lock(lock)  # fresh: its writer may be filling it right now
    old = time.time() - 60
    os.utime(lock, (old, old))
    assert remove_stale_empty_lock(lock) and not lock.exists()
    lock.write_text(f"{os.getpid()} host")  # a writer's id: the store's own check decides
    os.utime(lock, (old, old))
    assert not remove_stale_empty_lock(lock) and lock.exists()
    lock.write_bytes(b"\xff\xfe garbage")  # unreadable as a writer's id, and old
    os.utime(lock, (old, old))
    assert remove_stale_empty_lock(lock)


def test_a_stop_signal_while_the_block_ends_is_not_raised(monkeypatch):
    """A SIGTERM landing after the work, while interrupt_signals restores the handlers, must
    not escape from the restoring (it gave experiment run a traceback at the very end)."""
    import os
    import signal

    from graspsim.safety import interrupt_signals

    class Stop(Exception):
        pass

    real = signal.signal
    sent = []

    def restoring(sig, handler):
        if not sent and sig == signal.SIGINT:  # the first handler restored: TERM still ours
            sent.append(True)
            os.kill(os.getpid(), signal.SIGTERM)
        return real(sig, handler)

    with interrupt_signals((signal.SIGINT, signal.SIGTERM), lambda n: Stop(n)):
        monkeypatch.setattr(signal, "signal", restoring)
    monkeypatch.setattr(signal, "signal", real)
    assert sent == [True]
    with pytest.raises(Stop):  # while the block runs, the first stop signal is still raised
        with interrupt_signals((signal.SIGTERM,), lambda n: Stop(n)):
            os.kill(os.getpid(), signal.SIGTERM)
