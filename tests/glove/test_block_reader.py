"""The block CSV reader (preallocated float32 arrays) against a plain row-by-row reference."""

from pathlib import Path

import numpy as np
import pytest

from graspsim.errors import RecordingError
from graspsim.glove import frames, recording_io
from graspsim.glove.recording_io import count_line_ends, read_recording
from graspsim.types import CYBERGLOVE22_CHANNELS


def _reference(path: Path, lenient: bool = False):
    """Row by row into Python lists (the reader before blocks): times, values, labels, skipped."""
    text = path.read_bytes().decode("utf-8-sig")
    columns, times, rows, labels, phases, skipped = None, [], [], [], [], []
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or line.startswith("#"):
            continue
        parts = line.split(",")
        if columns is None:
            columns = [p.strip() for p in parts]
            ch = [i for i, c in enumerate(columns) if i > 0 and c not in ("label", "phase")]
            continue
        try:
            if len(parts) != len(columns):
                raise ValueError
            t, vals = float(parts[0]), [float(parts[i]) for i in ch]
            if not np.all(np.isfinite([t, *vals])):
                raise ValueError
        except ValueError:
            assert lenient
            skipped.append(lineno)
            continue
        times.append(t)
        rows.append(vals)
        if "label" in columns:
            labels.append(parts[columns.index("label")].strip())
        if "phase" in columns:
            phases.append(parts[columns.index("phase")].strip())
    return np.array(times), np.array(rows, dtype=float).reshape(len(rows), len(ch)), labels, \
        phases, skipped


def _write(path: Path, n: int, newline: str = "\n", bom: bool = False, trailing: bool = True,
           extras: bool = True, noise: bool = False, seed: int = 0) -> Path:
    rng = np.random.default_rng(seed)
    values = rng.integers(1, 255, (n, 22))
    cols = ["time", *CYBERGLOVE22_CHANNELS] + (["label", "phase"] if extras else [])
    lines = ["# format: graspsim-recording 1", "# units: raw", "# subject: s07", ",".join(cols)]
    for i, row in enumerate(values.tolist()):
        line = f"{i / 100:.4f}," + ",".join(map(str, row))
        if extras:
            line += f",power,{'rest' if i < n // 2 else 'hold'}"
        lines.append(line)
        if noise and i % 997 == 3:
            lines += ["", "# a comment in the middle", "   "]
        if noise and i % 1500 == 7:
            lines.append("0.5,not,a,row")
    text = newline.join(lines) + (newline if trailing else "")
    path.write_bytes((b"\xef\xbb\xbf" if bom else b"") + text.encode())
    return path


@pytest.mark.parametrize("n", [1, 7, 4095, 4096, 4097, 8193])
@pytest.mark.parametrize("newline", ["\n", "\r\n", "\r"])
def test_block_reader_matches_reference(tmp_path, n, newline):
    path = _write(tmp_path / "r.csv", n, newline=newline, bom=n == 7, trailing=n != 4097)
    rec = read_recording(path)
    times, values, labels, phases, _ = _reference(path)
    assert rec.values.dtype == np.float32 and rec.values.shape == (n, 22)
    assert rec.values.flags.c_contiguous and rec.values.base is None
    assert np.array_equal(rec.times, times) and np.array_equal(rec.values, values)
    assert list(rec.labels) == labels and list(rec.phases) == phases
    assert rec.meta["subject"] == "s07"


def test_block_reader_lenient_comments_blank_lines_and_small_blocks(tmp_path, monkeypatch):
    monkeypatch.setattr(frames, "BLOCK_ROWS", 5)
    path = _write(tmp_path / "r.csv", 5000, noise=True, extras=False)
    with pytest.raises(RecordingError, match=r"r\.csv:\d+: malformed row: expected 23 columns"):
        read_recording(path)
    rec = read_recording(path, lenient=True)
    times, values, _, _, skipped = _reference(path, lenient=True)
    assert np.array_equal(rec.times, times) and np.array_equal(rec.values, values)
    assert rec.labels is None and rec.phases is None
    assert rec.meta["skipped_lines"] == len(skipped) == 4
    assert rec.meta["skipped_line_numbers"] == skipped


def test_block_reader_grows_when_the_count_was_short(tmp_path, monkeypatch):
    monkeypatch.setattr(frames, "BLOCK_ROWS", 3)
    monkeypatch.setattr(recording_io, "count_line_ends", lambda p: 6)
    path = _write(tmp_path / "r.csv", 50)
    rec = read_recording(path)
    times, values, *_ = _reference(path)
    assert np.array_equal(rec.times, times) and np.array_equal(rec.values, values)


def test_block_reader_angles_keep_the_file_precision(tmp_path):
    rng = np.random.default_rng(3)
    values = rng.normal(0, 1.0, (300, 22))
    lines = ["# units: rad", "time," + ",".join(CYBERGLOVE22_CHANNELS)]
    lines += [f"{i / 50:.4f}," + ",".join(f"{x:.6f}" for x in row)
              for i, row in enumerate(values.tolist())]
    path = tmp_path / "a.csv"
    path.write_text("\n".join(lines) + "\n")
    rec = read_recording(path)
    _, ref, *_ = _reference(path)
    assert np.array_equal(rec.values, ref.astype(np.float32))
    assert np.max(np.abs(rec.values - ref)) < 5e-7  # below the 6 decimals the writer keeps


@pytest.mark.parametrize(("body", "match"), [
    ("0.0,1,2\n0.02,1,2\n0.01,1,2\n0.03,1,2\n0.02,1,2\n",
     r"r\.csv:5: time goes backwards \(0\.02 then 0\.01 s; 2 such frame"),
    ("0.0,1,2\n0.01,nan,2\n", r"r\.csv:4: malformed row: non-finite value"),
    ("0.0,1,2\n0.01,2,inf\n", r"r\.csv:4: malformed row: non-finite value"),
    ("0.0,1,2\n0.01,2,1e39\n", r"r\.csv:4: malformed row: value beyond the float32 range"),
    ("", r"r\.csv: no data rows"),
])
def test_block_reader_errors_name_the_line(tmp_path, body, match):
    path = tmp_path / "r.csv"
    path.write_text("# units: raw\ntime,a,b\n" + body)
    with pytest.raises(RecordingError, match=match):
        read_recording(path)


def test_count_line_ends_is_an_upper_bound(tmp_path):
    for text, lines in [(b"", 0), (b"a", 1), (b"a\n", 1), (b"a\r\nb", 2), (b"a\rb\rc\r", 3),
                        (b"a\nb\r\nc\rd", 4)]:
        (tmp_path / "f").write_bytes(text)
        assert count_line_ends(tmp_path / "f", chunk=2) >= lines
        assert count_line_ends(tmp_path / "f") == lines


def test_column_map_reader_uses_the_same_blocks(tmp_path, monkeypatch):
    monkeypatch.setattr(frames, "BLOCK_ROWS", 7)
    rng = np.random.default_rng(4)
    deg = np.round(rng.uniform(-20, 90, (500, 18)), 3)
    lines = ["tick;flag;" + ";".join(f"s{i}" for i in range(18))]
    lines += [f"{1000 + 2 * i};ok;" + ";".join(map(str, row)) for i, row in enumerate(deg)]
    lines.insert(300, "1598;ok;broken")
    (tmp_path / "x.txt").write_text("\n".join(lines) + "\n")
    (tmp_path / "map.yaml").write_text(
        "delimiter: ';'\nheader: true\ntime: {column: tick, ticks_hz: 200}\n"
        f"layout: cyberglove18\nchannels: {[f's{i}' for i in range(18)]}\nunits: deg\n"
        "ignore: [flag]\n")
    with pytest.raises(RecordingError, match=r"x\.txt:301: malformed line"):
        read_recording(tmp_path / "x.txt", column_map=tmp_path / "map.yaml")
    rec = read_recording(tmp_path / "x.txt", column_map=tmp_path / "map.yaml", lenient=True)
    assert rec.values.dtype == np.float32 and rec.units == "rad"
    assert np.array_equal(rec.times, (1000 + 2 * np.arange(500)) / 200 - 5.0)
    assert np.array_equal(rec.values, np.deg2rad(deg.astype(np.float32)))
    assert np.allclose(rec.values, np.deg2rad(deg), atol=1e-6)
    assert rec.meta["skipped_line_numbers"] == [301]
