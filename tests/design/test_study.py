"""Design studies: seeded proposals, a study that resumes after SIGTERM and kill -9 with the
history of an uninterrupted one, refusals of a foreign folder, and the report."""

from __future__ import annotations

import importlib.util
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from design_helpers import TINY, write_spec

from graspsim.cli import main
from graspsim.design import folder as files
from graspsim.design.objective import Engine
from graspsim.design.report import pareto_front, write_design_report
from graspsim.design.run import run_design_study
from graspsim.design.spec import load_design

optuna = pytest.importorskip("optuna")

ROOT = Path(__file__).resolve().parents[2]


def _proposals(spec, scores) -> list[dict]:
    from graspsim.design.study import propose

    study = optuna.create_study(direction="maximize")
    out = []
    for _ in range(len(scores)):
        trial, _, _ = propose(spec, study)
        out.append(dict(trial.params))
        study.tell(trial, scores[len(out) - 1])
    return out


def test_same_seed_same_designs(tmp_path):
    spec = load_design(write_spec(tmp_path, TINY.replace("startup: 2", "startup: 3")))
    other = load_design(write_spec(tmp_path, TINY.replace("seed: 3", "seed: 4"), "o.yaml"))
    scores = [0.1, 0.5, 0.2, 0.9, 0.4, 0.7]  # past the 3 random designs: TPE proper
    first = _proposals(spec, scores)
    assert first == _proposals(spec, scores)
    assert first != _proposals(other, scores)
    assert len({json.dumps(p, sort_keys=True) for p in first}) == len(first)


@pytest.fixture(scope="module")
def finished_study(tmp_path_factory):
    """The tiny study run to the end in one go (the reference history)."""
    folder = tmp_path_factory.mktemp("design")
    spec = load_design(write_spec(folder))
    summary = run_design_study(spec, folder / "study", quiet=True)
    return folder / "study", summary


def _history(root: Path) -> list[dict]:
    return files.read_lines(root / files.HISTORY)


def _start(spec: Path, out: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen([sys.executable, "-m", "graspsim", "design", "run", str(spec),
                             "-o", str(out), "--quiet"], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _wait_for_lines(proc: subprocess.Popen, path: Path, count: int) -> None:
    """Block until the study wrote ``count`` history lines (the process must still run)."""
    deadline = time.monotonic() + 240
    while len(files.read_lines(path)) < count:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the study wrote nothing"
        time.sleep(0.05)


def test_a_stopped_and_killed_study_resumes_with_the_same_history(tmp_path, finished_study):
    reference, _ = finished_study
    spec = write_spec(tmp_path)
    out = tmp_path / "study"
    proc = _start(spec, out)
    _wait_for_lines(proc, out / files.HISTORY, 1)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert "interrupted (SIGTERM); kept" in err and "finished design(s)" in err
    assert not (out / ".lock").exists()
    kept = [r["design"] for r in _history(out)]
    proc = _start(spec, out)  # go on, then kill -9 once one more design is stored
    second = proc.pid
    _wait_for_lines(proc, out / files.HISTORY, len(kept) + 1)
    proc.kill()
    proc.wait(timeout=60)
    assert (out / ".lock").exists()  # left by the killed writer, taken over below
    before = [r["design"] for r in _history(out)]
    assert main(["design", "run", str(spec), "-o", str(out), "--quiet"]) == 0
    started = [(e["pid"], e["design"]) for e in files.read_lines(out / files.EVENTS)
               if e["event"] == "start"]
    # a design finished before a run began is never evaluated again by it (one the SIGTERM
    # or the kill cut short, started but not stored, is)
    for name in kept:
        assert (second, name) not in started, (name, started)
    for name in before:
        assert (os.getpid(), name) not in started, (name, started)
    mine = [(r["design"], r["values"], r["tally"]) for r in _history(out)]
    theirs = [(r["design"], r["values"], r["tally"]) for r in _history(reference)]
    assert mine == theirs
    assert (files.read_json(out / files.BASE)["tally"]
            == files.read_json(reference / files.BASE)["tally"])


def test_a_folder_of_another_spec_is_refused(tmp_path, finished_study, capsys):
    reference, _ = finished_study
    other = write_spec(tmp_path, TINY.replace("seed: 3", "seed: 5"))
    assert main(["design", "run", str(other), "-o", str(reference)]) == 2
    assert "holds the study of another spec" in capsys.readouterr().err
    stray = tmp_path / "stray"
    stray.mkdir()
    (stray / "notes.txt").write_text("mine")
    assert main(["design", "run", str(other), "-o", str(stray)]) == 2
    assert "is not empty (notes.txt)" in capsys.readouterr().err


def test_pareto_front_keeps_the_undominated():
    points = [("a", 0.5, 9), ("b", 0.7, 9), ("c", 0.7, 3), ("d", 0.2, 2), ("e", 0.1, 5)]
    assert pareto_front(points) == ["d", "c"]


def test_report_of_a_tiny_study(tmp_path, finished_study):
    root, summary = finished_study
    out = tmp_path / "report"
    data = write_design_report(root, out, top=2)
    history = _history(root)
    assert data["designs"] == len(history) == 3
    ranked = sorted((r for r in history if not r["rejected"]), key=lambda r: -r["score"])
    assert [b["design"] for b in data["best"]] == [r["design"] for r in ranked[:2]]
    assert summary.best["design"] == data["best"][0]["design"]
    for figure in ("history.png", "pareto.png", "types.png", "render.png"):
        assert figure in data["figures"] and (out / figure).stat().st_size > 1000
    assert set(data["pareto_front"]) <= {r["design"] for r in history} | {"base"}
    text = (out / "report.md").read_text()
    assert "| base | " in text and f"Best design `{data['best'][0]['design']}`" in text
    best = out / "best" / data["best"][0]["design"]
    assert main(["hands", "check", str(best)]) == 0
    assert json.loads((out / "report.json").read_text())["best"] == data["best"]
    assert main(["design", "report", str(root), "-o", str(out)]) == 2  # exists: no --force


@pytest.mark.skipif(importlib.util.find_spec("ray") is None,
                    reason="ray is not installed (pip install 'graspsim[ray]')")
def test_ray_gives_the_same_history(tmp_path, finished_study):
    reference, _ = finished_study
    os.environ.setdefault("RAY_AUTH_MODE", "disabled")  # before ray is imported
    spec = load_design(write_spec(tmp_path))
    run_design_study(spec, tmp_path / "ray", engine=Engine(2, "ray"), quiet=True)
    assert not sys.modules["ray"].is_initialized()  # the run shut down the Ray it started
    mine = [(r["design"], r["values"], r["tally"]) for r in _history(tmp_path / "ray")]
    assert mine == [(r["design"], r["values"], r["tally"]) for r in _history(reference)]


def test_heldout_scoring_changes_without_a_new_search(tmp_path, finished_study):
    import shutil

    reference, _ = finished_study
    root = tmp_path / "study"
    shutil.copytree(reference, root)
    held = TINY + ("heldout: {objects: [bottle_60], grasp_types: [cylindrical], seeds: 1, "
                   "finalists: 1}\n")
    spec = load_design(write_spec(tmp_path, held))
    assert spec.hash == load_design(write_spec(tmp_path, TINY, "plain.yaml")).hash
    first = run_design_study(spec, root, quiet=True)
    best = first.best["design"]
    assert set(first.heldout) == {"base", best}
    assert first.ran == 0 and first.heldout[best]["trials"] == 1
    more = run_design_study(load_design(write_spec(tmp_path, held.replace("seeds: 1, f",
                                                                          "seeds: 2, f"))),
                            root, quiet=True)
    assert more.ran == 0 and more.heldout[best]["trials"] == 2
    assert files.read_json(root / files.HELDOUT) == more.heldout
    starts = [e for e in files.read_lines(root / files.EVENTS) if e["event"] == "start"]
    assert len(starts) == 3  # the reference's designs only: no design ran again


def test_tallies_count_the_stored_trial_rows(finished_study):
    from graspsim.experiments.store import read_results

    root, _ = finished_study
    for name, tally in [("base", files.read_json(root / files.BASE)["tally"]),
                        *((r["design"], r["tally"]) for r in _history(root)
                          if not r["rejected"])]:
        rows = read_results(root / "trials" / name / "can_66")
        assert tally["trials"] == len(rows) == 1
        held = int((rows["success"] & (rows["status"] == "ok")).sum())
        assert tally["by_type"]["cylindrical"] == [held, 1]
        assert tally["by_object"]["can_66"] == [held, 1]
