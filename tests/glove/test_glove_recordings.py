"""Recording io: graspsim CSV and npz round trips, column maps, malformed lines, replay CLI."""

import json
from pathlib import Path

import numpy as np
import pytest

from graspsim.cli import main
from graspsim.errors import RecordingError, SpecError
from graspsim.glove.columnmap import load_column_map
from graspsim.glove.recording_io import read_recording, write_recording
from graspsim.types import CYBERGLOVE18_CHANNELS, CYBERGLOVE22_CHANNELS, Recording

DATA = Path(__file__).parent / "data"


def _rec(units="raw"):
    rng = np.random.default_rng(1)
    n = 30
    values = rng.integers(1, 255, (n, 22)).astype(float)
    if units == "rad":
        values = rng.normal(0, 0.5, (n, 22))
    return Recording(np.arange(n) / 100.0, values, CYBERGLOVE22_CHANNELS, units, "cyberglove22",
                     100.0, ("power",) * n, tuple(["rest"] * 10 + ["hold"] * 20),
                     {"subject": "s07", "trial": 3, "object": "ball_80"})


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
@pytest.mark.parametrize("units", ["raw", "rad"])
def test_round_trip(tmp_path, suffix, units):
    rec = _rec(units)
    back = read_recording(write_recording(rec, tmp_path / f"r{suffix}"))
    assert back.channels == rec.channels and back.units == units and back.rate_hz == 100.0
    assert np.allclose(back.values, rec.values, atol=1e-6)
    assert np.allclose(back.times, rec.times)
    assert back.labels == rec.labels and back.phases == rec.phases
    assert back.meta["subject"] == "s07" and back.meta["trial"] == 3
    assert back.layout == "cyberglove22"


def test_npz_loads_without_pickle(tmp_path):
    path = write_recording(_rec(), tmp_path / "r.npz")
    with np.load(path, allow_pickle=False) as data:
        assert data["values"].shape == (30, 22)


def test_malformed_csv_line_names_file_and_line(tmp_path):
    path = write_recording(_rec(), tmp_path / "r.csv")
    lines = path.read_text().splitlines()
    bad = len(lines) - 5
    lines[bad] = lines[bad].replace(",", ",x", 1)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(RecordingError, match=rf"r\.csv:{bad + 1}:"):
        read_recording(path)
    rec = read_recording(path, lenient=True)
    assert len(rec) == 29 and rec.meta["skipped_lines"] == 1


def test_third_party_whitespace_split_datetime_radians():
    path, cmap = DATA / "lab_session.txt", DATA / "lab_session.columns.yaml"
    with pytest.raises(RecordingError, match=r"lab_session\.txt:41:"):
        read_recording(path, column_map=cmap)
    rec = read_recording(path, column_map=cmap, lenient=True)
    assert rec.channels == CYBERGLOVE18_CHANNELS and rec.units == "rad"
    assert len(rec) == 84 and rec.meta["skipped_lines"] == 1
    assert rec.times[0] == 0.0 and abs(rec.rate_hz - 25.0) < 1e-6
    assert abs(rec.times[-1] - 83 / 25) < 1e-6
    first = (DATA / "lab_session.txt").read_text().splitlines()[2].split()
    assert np.allclose(rec.values[0], [float(x) for x in first[3:21]])
    assert rec.meta["subject"] == "lab01"


def test_column_map_ticks_degrees_header_names(tmp_path):
    names = [f"s{i}" for i in range(18)]
    lines = ["tick;flag;" + ";".join(names)]
    for i in range(10):
        lines.append(f"{1000 + 2 * i};ok;" + ";".join(str(10.0 * i) for _ in names))
    (tmp_path / "x.txt").write_text("\n".join(lines) + "\n")
    (tmp_path / "map.yaml").write_text(
        "delimiter: ';'\nheader: true\ntime: {column: tick, ticks_hz: 200}\n"
        f"layout: cyberglove18\nchannels: {names}\nunits: deg\nignore: [flag]\n")
    rec = read_recording(tmp_path / "x.txt", column_map=tmp_path / "map.yaml")
    assert np.allclose(rec.times, np.arange(10) * 0.01)
    assert np.allclose(rec.values[3], np.deg2rad(30.0)) and rec.units == "rad"


def test_bad_column_map_names_field(tmp_path):
    (tmp_path / "m.yaml").write_text("layout: cyberglove18\nchannels: [1, 2]\ntime: {column: 0}\n")
    with pytest.raises(SpecError, match="channels"):
        load_column_map(tmp_path / "m.yaml")


def test_replay_cli_json(tmp_path, capsys):
    path = write_recording(_rec(), tmp_path / "r.csv")
    assert main(["glove", "replay", str(path), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["frames"] == 30 and summary["rate_hz"] == 100.0
    assert summary["labels"] == {"power": 30} and len(summary["channels"]) == 22
    assert abs(summary["duration_s"] - 0.29) < 1e-9


def test_replay_cli_error_is_one_line(tmp_path, capsys):
    (tmp_path / "bad.csv").write_text("nonsense\n")
    assert main(["glove", "replay", str(tmp_path / "bad.csv")]) == 2
    assert "bad.csv:1" in capsys.readouterr().err


def test_reading_a_long_csv_never_holds_it_as_python_floats(tmp_path):
    """Peak memory of the CSV reader grows by <= 2x the float32 array per frame (tracemalloc).

    Two files, 20,000 and 60,000 frames: the difference of the peaks over the difference of
    the decoded arrays is the per-frame cost (the parsing block is a constant in both).
    """
    import tracemalloc

    from graspsim.glove.recording_io import read_recording as read
    from graspsim.types import CYBERGLOVE22_CHANNELS

    rng = np.random.default_rng(5)
    peaks = []
    for n in (20_000, 60_000):
        values = rng.integers(1, 255, size=(n, 22))
        lines = ["# format: graspsim-recording 1", "# units: raw",
                 "time," + ",".join(CYBERGLOVE22_CHANNELS) + ",phase"]
        lines += [f"{i / 100:.4f}," + ",".join(map(str, row)) + ",hold"
                  for i, row in enumerate(values.tolist())]
        path = tmp_path / f"long{n}.csv"
        path.write_text("\n".join(lines) + "\n")
        del lines
        tracemalloc.start()
        rec = read(path)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        assert np.array_equal(rec.values, values) and len(rec) == n
        assert rec.values.dtype == np.float32
        peaks.append(peak)
        del rec
    per_frame = (peaks[1] - peaks[0]) / 40_000
    # Python lists of floats took ~12x, packed float64 blocks + one concatenation ~4x; now
    # float32 values + float64 times + the phase tuple (and its list while it is built)
    assert per_frame < 2 * 22 * 4, per_frame / (22 * 4)
