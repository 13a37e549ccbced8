"""Issue 22: inputs that ended in a traceback are one line on stderr and exit code 2.

A read-only working folder, an output naming a file where a folder is meant, a truncated
``_experiment.json``, a part file graspsim did not write, a damaged part.
"""

import contextlib
import os
import subprocess
from pathlib import Path

import pytest

from graspsim.cli import main

REPO = Path(__file__).resolve().parents[2]
BOX_OBJ = "\n".join([
    *(f"v {x} {y} {z}" for x in (-0.025, 0.025) for y in (-0.025, 0.025) for z in (-0.025, 0.025)),
    "f 1 3 2", "f 2 3 4", "f 5 6 7", "f 6 8 7", "f 1 2 5", "f 2 6 5",
    "f 3 7 4", "f 4 7 8", "f 1 5 3", "f 3 5 7", "f 2 4 6", "f 4 8 6"]) + "\n"
SPEC = "name: tiny\nhands: [bh3]\nobjects: [can_66]\ngrasp_types: [cylindrical]\nseeds: 1\n"


@contextlib.contextmanager
def _read_only_folder(path: Path, files: dict[str, str]):
    """A folder holding ``files`` that nobody may write: a read-only tmpfs for root (whom
    permissions do not stop), a folder without write permission otherwise."""
    path.mkdir()
    if os.geteuid() != 0:
        for name, text in files.items():
            (path / name).write_text(text)
        path.chmod(0o555)
        try:
            yield path
        finally:
            path.chmod(0o755)
        return
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=4m", "tmpfs", str(path)],
                      capture_output=True).returncode != 0:
        pytest.skip("cannot make a read-only folder here (root without mount)")
    try:
        for name, text in files.items():
            (path / name).write_text(text)
        subprocess.run(["mount", "-o", "remount,ro", str(path)], check=True)
        yield path
    finally:
        if subprocess.run(["umount", str(path)], capture_output=True).returncode != 0:
            subprocess.run(["umount", "-l", str(path)], capture_output=True)


@pytest.fixture
def read_only_cwd(tmp_path, monkeypatch):
    """The working folder is read-only (it holds box.obj and tiny.yaml)."""
    with _read_only_folder(tmp_path / "ro", {"box.obj": BOX_OBJ, "tiny.yaml": SPEC}) as ro:
        monkeypatch.chdir(ro)
        try:
            yield ro
        finally:
            os.chdir(tmp_path)  # out of the mount, so it can be unmounted


def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if not ln.startswith("note: ")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


READ_ONLY_WRITERS = {
    "demo": ["demo", "--per-type", "1", "--hands", "bh3", "--quiet"],
    "trial-png": ["trial", "--hand", "bh3", "--object", "can_66", "--grasp", "cylindrical",
                  "--png", "t.png"],
    "hands-render": ["hands", "render", "bh3", "-o", "h.png"],
    "objects-import": ["objects", "import", "box.obj", "--name", "box", "--mass", "0.1"],
    "experiment-run": ["experiment", "run", "tiny.yaml", "-o", "res", "--quiet"],
    "glove-synth": ["glove", "synth", "--subjects", "1", "--trials", "1", "-o", "syn"],
    "plan-out": ["plan", "--hand", "bh3", "--object", "can_66", "--grasp", "cylindrical",
                 "--budget", "8", "--top-k", "1", "--seeds", "1", "--out", "p.json"],
}


@pytest.mark.parametrize("name", sorted(READ_ONLY_WRITERS))
def test_a_read_only_working_folder_is_one_line(name, read_only_cwd, capsys):
    assert main(READ_ONLY_WRITERS[name]) == 2
    line = _one_line(capsys)
    assert line.startswith("graspsim: error: "), line
    assert "Read-only file system" in line or "Permission denied" in line, line
    assert sorted(p.name for p in read_only_cwd.iterdir()) == ["box.obj", "tiny.yaml"]


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """A results folder of one stored trial."""
    root = tmp_path_factory.mktemp("results")
    (root / "tiny.yaml").write_text(SPEC)
    assert main(["experiment", "run", str(root / "tiny.yaml"), "-o", str(root / "res"),
                 "--quiet"]) == 0
    return root / "res"


def test_report_into_a_read_only_folder_is_one_line(results, read_only_cwd, capsys):
    assert main(["experiment", "report", str(results), "-o", "rep"]) == 2
    line = _one_line(capsys)
    assert "Read-only file system" in line or "Permission denied" in line, line
    assert not (read_only_cwd / "rep").exists()


@pytest.mark.parametrize("command", ["run", "report"])
def test_output_naming_a_file_is_one_line(command, results, tmp_path, capsys):
    afile = tmp_path / "afile"
    afile.write_text("keep\n")
    argv = (["experiment", "run", str(results.parent / "tiny.yaml"), "-o", str(afile)]
            if command == "run" else ["experiment", "report", str(results), "-o", str(afile)])
    assert main(argv) == 2
    assert "is a file" in _one_line(capsys)
    assert afile.read_text() == "keep\n"


def _copy(results: Path, to: Path) -> Path:
    import shutil

    shutil.copytree(results, to)
    return to


@pytest.mark.parametrize("command", ["run", "report"])
def test_a_truncated_manifest_is_one_line(command, results, tmp_path, capsys):
    folder = _copy(results, tmp_path / "res")
    manifest = folder / "_experiment.json"
    manifest.write_text(manifest.read_text()[:100])
    argv = (["experiment", "run", str(results.parent / "tiny.yaml"), "-o", str(folder),
             "--quiet"] if command == "run" else
            ["experiment", "report", str(folder), "-o", str(tmp_path / "rep")])
    assert main(argv) == 2
    line = _one_line(capsys)
    assert "_experiment.json" in line and "not valid JSON" in line


@pytest.mark.parametrize("command", ["run", "report"])
def test_a_foreign_parquet_file_is_one_line(command, results, tmp_path, capsys):
    import pyarrow as pa
    import pyarrow.parquet as pq

    folder = _copy(results, tmp_path / "res")
    pq.write_table(pa.table({"a": [1, 2]}), folder / "part-000009-1.parquet")
    argv = (["experiment", "run", str(results.parent / "tiny.yaml"), "-o", str(folder),
             "--quiet"] if command == "run" else
            ["experiment", "report", str(folder), "-o", str(tmp_path / "rep")])
    assert main(argv) == 2
    line = _one_line(capsys)
    assert "part-000009-1.parquet" in line and "not a part written by" in line


@pytest.mark.parametrize("command", ["run", "report"])
def test_an_empty_part_file_is_one_line(command, results, tmp_path, capsys):
    folder = _copy(results, tmp_path / "res")
    (folder / "part-000009-1.parquet").write_bytes(b"")
    argv = (["experiment", "run", str(results.parent / "tiny.yaml"), "-o", str(folder),
             "--quiet"] if command == "run" else
            ["experiment", "report", str(folder), "-o", str(tmp_path / "rep")])
    code = main(argv)
    err = capsys.readouterr().err
    assert "Traceback" not in err
    # the store may set a damaged part aside and carry on (its owner decides); if it
    # refuses, the refusal is one line
    assert code == 0 or (code == 2 and err.strip().count("\n") == 0), err


def test_an_os_error_of_any_command_is_one_line(monkeypatch, capsys):
    import graspsim.cli.objects as objects

    def refuse(_args):
        raise OSError(28, "No space left on device", "objects/mug/mug.obj")

    monkeypatch.setattr(objects, "_list", refuse)
    assert main(["objects", "list"]) == 2
    assert _one_line(capsys) == "graspsim: error: objects/mug/mug.obj: No space left on device"


def test_an_old_empty_lock_is_taken_over_a_fresh_one_refused(results, tmp_path, capsys):
    import time

    folder = _copy(results, tmp_path / "res")
    lock = folder / ".lock"
    lock.write_text("")  # a run killed between creating its lock and writing its pid
    spec = str(results.parent / "tiny.yaml")
    assert main(["experiment", "run", spec, "-o", str(folder), "--quiet"]) == 2
    assert "another run" in _one_line(capsys)  # fresh: its writer may be filling it now
    old = time.time() - 60
    os.utime(lock, (old, old))
    assert main(["experiment", "run", spec, "-o", str(folder), "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "named no writer and is old: removed it" in err
    assert not lock.exists()


def test_a_signal_while_the_results_folder_opens_is_one_line(results, tmp_path, monkeypatch,
                                                             capsys):
    import signal

    import graspsim.experiments.runner as runner

    real_open = runner.ResultsStore.open

    def open_then_signalled(self, *args, **kwargs):
        os.kill(os.getpid(), signal.SIGTERM)  # arrives before the run's own try block
        return real_open(self, *args, **kwargs)

    monkeypatch.setattr(runner.ResultsStore, "open", open_then_signalled)
    folder = tmp_path / "res"
    assert main(["experiment", "run", str(results.parent / "tiny.yaml"), "-o", str(folder),
                 "--quiet"]) == 143
    assert _one_line(capsys).startswith("graspsim: interrupted (SIGTERM); no trial run")
    assert not (folder / ".lock").exists()
