"""Raw values outside the layout's range: refused with file, line and column, or accepted."""

from __future__ import annotations

import numpy as np
import pytest

from graspsim.cli import main
from graspsim.errors import RecordingError
from graspsim.glove.recording_io import read_recording, write_recording
from graspsim.types import CYBERGLOVE22_CHANNELS, Recording


def _csv(tmp_path, value, extra_header=""):
    rows = np.full((20, 22), 100.0)
    rows[13, 4] = value
    rec = Recording(np.arange(20) / 100, rows, CYBERGLOVE22_CHANNELS, "raw", "cyberglove22",
                    100.0)
    path = write_recording(rec, tmp_path / "r.csv")
    if extra_header:
        text = path.read_text().replace("# units: raw\n", f"# units: raw\n{extra_header}\n")
        path.write_text(text)
    return path


@pytest.mark.parametrize("value", [256, -1, 1000])
def test_out_of_range_csv_is_refused_with_line_and_column(tmp_path, value):
    path = _csv(tmp_path, value)
    lines = path.read_text().splitlines()
    line = next(i for i, t in enumerate(lines, 1) if t.startswith("0.13,"))
    with pytest.raises(RecordingError, match=rf"r\.csv:{line}: column 6 \(index\.mcp\): raw "
                       rf"value {value} outside the cyberglove22 range 0\.\.255"):
        read_recording(path)
    rec = read_recording(path, allow_out_of_range=True)
    assert rec.values[13, 4] == value


def test_a_long_recording_is_checked_to_its_last_row(tmp_path):
    """The reader works in blocks of rows: a bad value deep in a 10 000-frame take (third
    block) is refused at its own line, like one in the first rows."""
    rows = np.full((10_000, 22), 100.0)
    rows[9_000, 1] = 300.0
    rec = Recording(np.arange(10_000) / 100, rows, CYBERGLOVE22_CHANNELS, "raw", "cyberglove22",
                    100.0)
    path = write_recording(rec, tmp_path / "long.csv")
    lines = path.read_text().splitlines()
    line = next(i for i, t in enumerate(lines, 1) if t.startswith("90.0,") or t.startswith("90,"))
    with pytest.raises(RecordingError, match=rf"long\.csv:{line}: column 3 \(thumb\.mcp\): raw "
                       rf"value 300 outside"):
        read_recording(path)


def test_in_range_and_declared_range_are_accepted(tmp_path):
    assert read_recording(_csv(tmp_path, 255)).values[13, 4] == 255
    rec = read_recording(_csv(tmp_path, 1000, "# raw_range: 0 1023"))
    assert rec.values[13, 4] == 1000
    with pytest.raises(RecordingError, match="outside the declared range 0..1023"):
        read_recording(_csv(tmp_path, 1024, "# raw_range: 0 1023"))
    with pytest.raises(RecordingError, match=r"r\.csv: header raw_range: expected two numbers"):
        read_recording(_csv(tmp_path, 10, "# raw_range: lots"))


def test_angles_are_not_range_checked(tmp_path):
    rec = Recording(np.arange(5) / 100, np.full((5, 22), 300.0), CYBERGLOVE22_CHANNELS, "deg",
                    "cyberglove22", 100.0)
    assert len(read_recording(write_recording(rec, tmp_path / "a.csv"))) == 5


def test_out_of_range_npz_is_refused_naming_the_frame(tmp_path):
    rows = np.full((8, 22), 100.0)
    rows[5, 21] = 300
    rec = Recording(np.arange(8) / 100, rows, CYBERGLOVE22_CHANNELS, "raw", "cyberglove22", 100.0)
    path = write_recording(rec, tmp_path / "r.npz")
    with pytest.raises(RecordingError, match=r"r\.npz: frame 5: column 22 \(wrist\.abduction\)"):
        read_recording(path)
    assert read_recording(path, allow_out_of_range=True).values[5, 21] == 300


def test_column_map_range(tmp_path):
    names = [f"s{i}" for i in range(3)]
    (tmp_path / "x.txt").write_text("t,s0,s1,s2\n0,1,2,3\n0.01,4,1200,6\n")
    (tmp_path / "m.yaml").write_text(
        f"delimiter: ','\nheader: true\ntime: {{column: t}}\nchannel_names: {names}\n"
        f"channels: {names}\nraw_range: [0, 1000]\n")
    with pytest.raises(RecordingError, match=r"x\.txt:3: column 3 \(s1\): raw value 1200 "
                       "outside the m range 0..1000"):
        read_recording(tmp_path / "x.txt", column_map=tmp_path / "m.yaml")
    rec = read_recording(tmp_path / "x.txt", column_map=tmp_path / "m.yaml",
                         allow_out_of_range=True)
    assert rec.values[1, 1] == 1200


def test_cli_refuses_in_one_line_and_the_flag_accepts(tmp_path, capsys):
    path = _csv(tmp_path, 400)
    assert main(["glove", "replay", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "r.csv:" in err and "--allow-out-of-range" in err
    assert "Traceback" not in err
    assert main(["glove", "replay", str(path), "--allow-out-of-range", "--json"]) == 0


def test_train_and_eval_take_the_flag(tmp_path, capsys):
    from graspsim.assets import data_dir

    data = tmp_path / "data"
    data.mkdir()
    for g in ("chuck", "cylindrical", "hook", "lateral_pinch", "power"):
        for k in (1, 2, 3):
            text = (data_dir("recordings") / "synthetic" / "s01" / f"{g}_{k:02d}.csv").read_text()
            if (g, k) == ("hook", 2):
                head, sep, rest = text.partition("\n0.02,")
                text = head + sep + "300," + rest.split(",", 1)[1]
            (data / f"{g}_{k:02d}.csv").write_text(text)
    argv = ["classify", "train", "--data", str(data), "--model", "gmm", "--cv", "none", "-o",
            str(tmp_path / "m")]
    assert main(argv) == 2
    assert "hook_02.csv:" in capsys.readouterr().err
    assert main([*argv, "--allow-out-of-range"]) == 0
    capsys.readouterr()
    assert main(["classify", "eval", "--model", str(tmp_path / "m"), "--data", str(data),
                 "--protocol", "kfold", "--folds", "3", "--allow-out-of-range", "--json"]) == 0


def test_every_command_that_reads_recordings_offers_the_flag_the_error_names():
    """The refusal says 'pass --allow-out-of-range': each reader of recordings must take it."""
    import argparse

    from graspsim.cli import build_parser
    from graspsim.glove.layouts import OUT_OF_RANGE_FLAG

    def walk(parser, path):
        yield path, parser
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    yield from walk(sub, (*path, name))

    readers = [(path, p) for path, p in walk(build_parser(), ("graspsim",))
               if "--column-map" in p._option_string_actions]
    assert len(readers) >= 6  # replay, calibrate, train, eval, predict, map, map tune, run
    for path, p in readers:
        assert OUT_OF_RANGE_FLAG in p._option_string_actions, path


def test_map_refuses_then_reads_with_the_flag(tmp_path, capsys):
    from graspsim.assets import data_dir

    path = _csv(tmp_path, 300)
    cal = str(data_dir("recordings") / "synthetic" / "s01" / "calibration.yaml")
    assert main(["map", "--hand", "bh3", str(path), "--calibration", cal]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "outside the cyberglove22 range" in err
    assert main(["map", "--hand", "bh3", str(path), "--calibration", cal,
                 "--allow-out-of-range"]) == 0
