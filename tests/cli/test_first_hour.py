"""Issue 22, the first hour: what a new user met on a fresh clone, and the CLI's limits."""

import argparse
import re
import shutil
from pathlib import Path

import pytest

from graspsim.assets import data_dir
from graspsim.cli import main

REPO = Path(__file__).resolve().parents[2]
SPEC = "name: tiny\nhands: [bh3]\nobjects: [can_66]\ngrasp_types: [cylindrical]\nseeds: 1\n"


def _models(tmp_path: Path, monkeypatch) -> Path:
    """A working folder whose ./models holds a broken hand and one that says it is bh3."""
    models = tmp_path / "models"
    (models / "broken").mkdir(parents=True)
    (models / "broken" / "hand.yaml").write_text("name: broken\nfingers: {}\n")
    (models / "dup").mkdir()
    shutil.copy(data_dir("models") / "bh3" / "hand.yaml", models / "dup" / "hand.yaml")
    monkeypatch.chdir(tmp_path)
    return models


def test_hands_list_shows_a_broken_hand_with_its_error_and_carries_on(tmp_path, monkeypatch,
                                                                      capsys):
    _models(tmp_path, monkeypatch)
    assert main(["hands", "list"]) == 0
    out = capsys.readouterr().out
    rows = {line.split()[0]: line for line in out.splitlines()[1:]}
    assert {"bh3", "sah", "human", "broken", "dup"} <= set(rows)
    assert "broken:" in rows["broken"] and "palm: missing required field" in rows["broken"]
    assert rows["sah"].split()[1:3] == ["13", "17"]


def test_a_hand_yaml_naming_another_hand_is_not_listed_twice(tmp_path, monkeypatch, capsys):
    _models(tmp_path, monkeypatch)
    assert main(["hands", "list", "--json"]) == 0
    import json

    rows = json.loads(capsys.readouterr().out)
    names = [r["name"] for r in rows]
    assert names.count("bh3") == 1 and "dup" in names
    dup = next(r for r in rows if r["name"] == "dup")
    assert dup["declared_name"] == "bh3"
    broken = next(r for r in rows if r["name"] == "broken")
    assert "palm" in broken["error"]


def test_experiment_show_is_readable_and_ignores_an_unrelated_broken_hand(tmp_path, monkeypatch,
                                                                         capsys):
    _models(tmp_path, monkeypatch)
    assert main(["experiment", "show", str(data_dir("experiments") / "hands.yaml")]) == 0
    out = capsys.readouterr().out
    assert "None" not in out and "{" not in out and "': " not in out, out
    assert re.search(r"grasp types\s+suited \(each object's own grasp types\)", out)
    assert re.search(r"hands\s+bh3, sah, human", out)
    assert re.search(r"seeds\s+10 \(0\.\.9\)", out) and re.search(r"sweep\s+none", out)


def test_experiment_alone_prints_the_experiment_help(capsys):
    assert main(["experiment"]) == 2
    out = capsys.readouterr().out
    assert out.startswith("usage: graspsim experiment")
    assert "run" in out and "report" in out and "show" in out
    assert "Glove-driven grasp planning" not in out  # not the top-level help


def test_run_on_a_two_row_recording_says_no_trials(tmp_path, capsys):
    source = data_dir("recordings") / "demo" / "demo01"
    lines = (source / "power_01.csv").read_text().splitlines()
    header = next(i for i, ln in enumerate(lines) if not ln.startswith("#"))
    (tmp_path / "power_01.csv").write_text("\n".join(lines[:header + 3]) + "\n")
    shutil.copy(source / "calibration.yaml", tmp_path)
    assert main(["run", "--source", f"replay:{tmp_path / 'power_01.csv'}", "--hands", "bh3",
                 "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "bh3 n/a (no trials)" in out and "nan" not in out


def test_view_without_a_display_is_one_line(tmp_path, monkeypatch, capsys):
    rrd = tmp_path / "x.rrd"
    rrd.write_bytes(b"RRF2")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    assert main(["view", str(rrd)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no display" in err and str(rrd) in err


@pytest.mark.parametrize("hands", ["", " , ", "bh3,bh3"])
def test_demo_refuses_no_hands_or_a_hand_twice(hands, tmp_path, capsys):
    assert main(["demo", "--hands", hands, "--out", str(tmp_path / "d"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--hands" in err
    assert not (tmp_path / "d").exists()


def test_demo_per_type_beyond_the_recordings_is_capped_with_a_note(capsys):
    from graspsim.cli.demo import _per_type
    from graspsim.pipeline.demo import demo_recordings

    args = argparse.Namespace(per_type=1000, recordings=None)
    assert _per_type(args) == 6
    assert "--per-type 1000" in capsys.readouterr().err
    assert _per_type(argparse.Namespace(per_type=2, recordings=None)) == 2
    picked = demo_recordings(1000)
    assert len(picked) == len(set(picked)) == 30  # each shipped recording once


def test_jobs_above_the_cpus_are_capped_with_a_note(tmp_path, monkeypatch, capsys):
    import graspsim.experiments.runner as runner

    seen = {}
    real = runner.run_experiment

    def spy(spec, out, jobs=1, **kwargs):
        seen["jobs"] = jobs
        return real(spec, out, jobs=jobs, **kwargs)

    monkeypatch.setattr(runner, "run_experiment", spy)
    monkeypatch.setattr("graspsim.cli.experiment._cpus", lambda: 2)
    (tmp_path / "tiny.yaml").write_text(SPEC)
    assert main(["experiment", "run", str(tmp_path / "tiny.yaml"), "-o", str(tmp_path / "r"),
                 "--jobs", "1000", "--quiet"]) == 0
    assert seen["jobs"] == 2
    assert "note: --jobs 1000 is more than the 2 CPU(s) here; using 2" in capsys.readouterr().err


def test_readme_says_how_to_get_graspsim_on_path_and_names_shipped_objects():
    from graspsim.scene import list_objects

    text = (REPO / "README.md").read_text()
    assert ".venv/bin/graspsim" in text and "source .venv/bin/activate" in text
    rendered = re.findall(r"graspsim objects render (\S+)", text)
    assert rendered and set(rendered) <= set(list_objects()), rendered
    assert "143 after SIGTERM" in text and "130 after Ctrl-C" in text


def test_make_demo_is_re_runnable_on_its_own_folder_only():
    makefile = (REPO / "Makefile").read_text()
    recipe = makefile.split("\ndemo:", 1)[1].split("\n\n", 1)[0]
    assert "graspsim demo --out demo-out --force" in recipe
    assert "replacing demo-out" in recipe  # it says so
