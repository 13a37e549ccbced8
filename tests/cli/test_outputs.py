"""Every command that writes a file or folder refuses an existing one unless --force."""

import pytest

from graspsim.assets import data_dir
from graspsim.cli import main

S01 = data_dir("recordings") / "synthetic" / "s01"
CAL, POWER = str(S01 / "calibration.csv"), str(S01 / "power_01.csv")

#: (argv with OUT where the output goes, kind of output)
WRITERS = [
    (["hands", "render", "bh3", "-o", "OUT"], "file"),
    (["objects", "render", "can_66", "-o", "OUT"], "file"),
    (["trial", "--hand", "bh3", "--object", "can_66", "--grasp", "power", "--rrd", "OUT"],
     "file"),
    (["trial", "--hand", "bh3", "--object", "can_66", "--grasp", "power", "--png", "OUT"],
     "file"),
    (["glove", "calibrate", CAL, "-o", "OUT"], "file"),
    (["glove", "personalise", "session.csv", "-o", "OUT"], "file"),
    (["map", "--hand", "bh3", POWER, "--trajectory", "OUT"], "file"),
    (["map", "tune", "--hand", "bh3", POWER, "-o", "OUT"], "file"),
    (["classify", "eval", "--model-type", "gmm", "--data", str(S01), "--protocol", "kfold",
      "--plot", "OUT"], "file"),
    (["run", "--source", f"replay:{POWER}", "--hands", "bh3", "--video", "OUT"], "file"),
    (["glove", "synth", "--subjects", "1", "--trials", "1", "-o", "OUT"], "folder"),
    (["glove", "stretch-synth", "--subjects", "1", "-o", "OUT"], "folder"),
]


def _argv(argv, out):
    return [str(out) if a == "OUT" else a for a in argv]


@pytest.mark.parametrize("argv,kind", WRITERS, ids=lambda v: "-".join(v[:2]) if
                         isinstance(v, list) else v)
def test_an_existing_output_is_refused_before_any_work(argv, kind, tmp_path, capsys):
    out = tmp_path / "out"
    precious = out / "keep.txt" if kind == "folder" else out
    precious.parent.mkdir(exist_ok=True)
    precious.write_text("precious\n")
    assert main(_argv(argv, out)) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "already exists" in err and "--force" in err, err
    assert precious.read_text() == "precious\n"
    assert sorted(p.name for p in tmp_path.rglob("*")) == sorted(
        ["out", "keep.txt"] if kind == "folder" else ["out"])  # no lock or partial file left


@pytest.mark.parametrize("argv", [WRITERS[0][0], WRITERS[4][0], WRITERS[7][0]],
                         ids=["hands-render", "glove-calibrate", "map-tune"])
def test_force_replaces_it(argv, tmp_path, capsys):
    out = tmp_path / ("out.png" if "render" in argv else "out.yaml")
    out.write_text("old\n")
    assert main([*_argv(argv, out), "--force"]) == 0
    assert out.read_bytes() != b"old\n" and out.stat().st_size > 100
    assert sorted(p.name for p in tmp_path.iterdir()) == [out.name]  # the lock is gone


def test_a_picture_needs_a_png_name(tmp_path, capsys):
    assert main(["hands", "render", "bh3", "-o", str(tmp_path / "hand.jpeg")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not a .png file name" in err
    assert not list(tmp_path.iterdir())
