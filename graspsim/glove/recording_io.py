"""Read and write glove recordings: graspsim CSV, ``.npz`` and any text file via a column map.

The graspsim CSV format is documented in docs/recordings.md: ``#``-comment header lines
``key: value`` (format, layout, units, rate_hz, channels, then free metadata such as subject,
grasp_type, object, trial), one header row ``time,<channels...>[,label][,phase]``, then one
row per frame.
"""

from __future__ import annotations

import json
import math
import os
import zipfile
from pathlib import Path
from typing import TextIO

import numpy as np
import yaml

from graspsim.errors import RecordingError, SpecError
from graspsim.glove.frames import F32_MAX, FrameArrays, count_line_ends
from graspsim.glove.layouts import (
    RAW_RANGE_KEY,
    UNITS,
    layout_name_for,
    out_of_range,
    out_of_range_message,
    raw_range_for,
)
from graspsim.glove.rate import backwards_message
from graspsim.glove.textio import not_utf8
from graspsim.safety import atomic_output
from graspsim.types import Recording

FORMAT_TAG = "graspsim-recording 1"
RESERVED_KEYS = ("format", "layout", "units", "rate_hz", "channels")
OPTIONAL_COLUMNS = ("label", "phase")


def read_recording(path: str | os.PathLike, column_map=None, lenient: bool = False,
                   allow_out_of_range: bool = False) -> Recording:
    """Read a graspsim CSV, a ``.npz``, or (with ``column_map``) any text recording.

    Raw values outside the layout's range (CyberGlove 0..255, or the file's own
    ``# raw_range: LOW HIGH``) are refused naming the line and column, unless
    ``allow_out_of_range``.
    """
    path = Path(path)
    if not path.is_file():
        raise RecordingError(f"{path}: no such recording file")
    if column_map is not None:
        from graspsim.glove.columnmap import read_with_column_map

        return read_with_column_map(path, column_map, lenient=lenient,
                                    allow_out_of_range=allow_out_of_range)
    if path.suffix == ".npz":
        return _read_npz(path, allow_out_of_range)
    return _read_csv(path, lenient, allow_out_of_range)


def write_recording(rec: Recording, path: str | os.PathLike) -> Path:
    """Write a recording as graspsim CSV (``.csv``) or ``.npz`` (chosen by the suffix)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".npz":
        _write_npz(rec, path)
        return path
    with RecordingWriter(path, rec.channels, units=rec.units, layout=rec.layout,
                         rate_hz=rec.rate_hz, meta=rec.meta,
                         with_labels=rec.labels is not None,
                         with_phases=rec.phases is not None) as writer:
        writer.write_many(rec.times, rec.values, rec.labels, rec.phases)
    return path


def _format_number(x: float, integral: bool) -> str:
    if integral:
        return str(int(x))
    text = f"{x:.6f}".rstrip("0")
    return text[:-1] if text.endswith(".") else text


def _format_time(t: float) -> str:
    text = f"{t:.4f}".rstrip("0")
    return text + "0" if text.endswith(".") else text


class RecordingWriter:
    """Streaming graspsim CSV writer: header first, rows as they come, flushed often.

    Used by ``graspsim glove record`` so a recording cut short by a glove error is still a
    complete, readable file up to the last frame received.
    """

    def __init__(self, path: str | os.PathLike, channels, units: str = "raw",
                 layout: str | None = None, rate_hz: float | None = None, meta: dict | None = None,
                 with_labels: bool = False, with_phases: bool = False, flush_every: int = 50):
        if units not in UNITS:
            raise RecordingError(f"{path}: units must be one of {UNITS}, got {units!r}")
        self.path = Path(path)
        self.channels = tuple(channels)
        self.units = units
        self.with_labels, self.with_phases = with_labels, with_phases
        self.flush_every = flush_every
        self.frames = 0
        self._fh: TextIO = open(self.path, "w", newline="")
        layout = layout or layout_name_for(self.channels)
        lines = [f"# format: {FORMAT_TAG}", f"# layout: {layout}", f"# units: {units}"]
        if rate_hz:
            lines.append(f"# rate_hz: {rate_hz:g}")
        lines.append(f"# channels: {' '.join(self.channels)}")
        for key, value in (meta or {}).items():
            if key in RESERVED_KEYS or "\n" in str(key) or "\n" in str(value):
                continue
            lines.append(f"# {key}: {json.dumps(value) if not isinstance(value, str) else value}")
        cols = ["time", *self.channels]
        cols += ["label"] if with_labels else []
        cols += ["phase"] if with_phases else []
        lines.append(",".join(cols))
        self._fh.write("\n".join(lines) + "\n")
        self._fh.flush()

    def write_many(self, times, values, labels=None, phases=None) -> None:
        """Append frames: times (k,), values (k, channels), optional per-frame strings."""
        values = np.asarray(values, dtype=float)
        if values.ndim != 2 or values.shape[1] != len(self.channels):
            raise RecordingError(f"{self.path}: expected values of shape (k, {len(self.channels)})")
        integral = self.units == "raw" and bool(np.all(values == np.rint(values)))
        if integral:
            body = [",".join(map(str, row)) for row in values.astype(np.int64).tolist()]
        else:
            body = [",".join(_format_number(x, False) for x in row) for row in values.tolist()]
        out = []
        for i, t in enumerate(np.asarray(times, dtype=float).tolist()):
            row = _format_time(t) + "," + body[i]
            if self.with_labels:
                row += "," + (labels[i] if labels is not None else "")
            if self.with_phases:
                row += "," + (phases[i] if phases is not None else "")
            out.append(row)
        if out:
            self._fh.write("\n".join(out) + "\n")
        self.frames += len(out)
        self._fh.flush()

    def write_frame(self, time: float, values, label: str | None = None,
                    phase: str | None = None) -> None:
        """Append one frame (flushed every ``flush_every`` frames and on close)."""
        vals = np.asarray(values, dtype=float)
        integral = self.units == "raw" and bool(np.all(vals == np.rint(vals)))
        row = _format_time(time) + "," + ",".join(_format_number(x, integral) for x in vals)
        if self.with_labels:
            row += "," + (label or "")
        if self.with_phases:
            row += "," + (phase or "")
        self._fh.write(row + "\n")
        self.frames += 1
        if self.frames % self.flush_every == 0:
            self._fh.flush()

    def close(self) -> None:
        """Flush and close the file."""
        if not self._fh.closed:
            self._fh.flush()
            os.fsync(self._fh.fileno())
            self._fh.close()

    def __enter__(self) -> RecordingWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _parse_meta_value(text: str):
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError:
        return text
    return value if isinstance(value, (int, float, bool, str, list)) else text


def _range_check(path: Path, header: dict, columns: list[str], ch_idx: list[int]):
    """The check of raw values against the layout's (or the header's) range, or None."""
    channels = tuple(columns[i] for i in ch_idx)
    layout = str(header.get("layout", layout_name_for(channels)))
    if str(header.get("units", "raw")) != "raw":
        return None
    try:
        bounds = raw_range_for(layout, header.get(RAW_RANGE_KEY), f"{path}: header {RAW_RANGE_KEY}")
    except SpecError as exc:
        raise RecordingError(str(exc)) from None
    if bounds is None:
        return None

    def check(block: np.ndarray, lines: list[int]) -> None:
        hit = out_of_range(block, bounds)
        if hit is not None:
            r, c = hit
            raise RecordingError(out_of_range_message(
                f"{path}:{lines[r]}", channels[c], ch_idx[c] + 1, float(block[r, c]),
                layout if RAW_RANGE_KEY not in header else "declared", bounds))
    return check


def _read_csv(path: Path, lenient: bool, allow_out_of_range: bool = False) -> Recording:
    header: dict[str, object] = {}
    columns: list[str] | None = None
    frames: FrameArrays | None = None
    labels: list[str] = []
    phases: list[str] = []
    strings: dict[str, str] = {}  # one object per distinct label/phase, not one per frame
    skipped: list[int] = []
    n_skipped = 0
    prev_t = -np.inf
    backwards: list = []  # (line, previous time, time) of the first frame going back
    n_backwards = 0
    try:  # a BOM (Excel) is fine; bytes that are not UTF-8 are caught per line below
        capacity = count_line_ends(path)
        fh = open(path, newline="", encoding="utf-8-sig", errors="surrogateescape")
    except OSError as exc:
        raise RecordingError(f"{path}: cannot open: {exc}") from exc
    with fh:
        for lineno, line in enumerate(fh, start=1):
            line = line.rstrip("\r\n")
            if not line.strip():
                continue
            bad = not_utf8(line)
            if bad is not None:
                if lenient and columns is not None:
                    n_skipped += 1
                    if len(skipped) < 100:
                        skipped.append(lineno)
                    continue
                hint = "; --lenient skips such rows, not the header" if lenient else ""
                raise RecordingError(f"{path}:{lineno}: not UTF-8 text (byte 0x{bad:02x}{hint})")
            if line.startswith("#"):
                if columns is None and ":" in line:
                    key, _, value = line[1:].partition(":")
                    header[key.strip()] = value.strip()
                continue
            parts = line.split(",")
            if columns is None:
                columns = [p.strip() for p in parts]
                if not columns or columns[0] != "time":
                    raise RecordingError(
                        f"{path}:{lineno}: expected a header row starting with 'time', "
                        f"got {line[:60]!r} (is this a third-party file? use a column map)")
                dup = sorted({c for c in columns if columns.count(c) > 1})
                if dup:
                    raise RecordingError(f"{path}:{lineno}: duplicate column {dup[0]!r} in the "
                                         "header")
                has_label, has_phase = "label" in columns, "phase" in columns
                ch_idx = [i for i, c in enumerate(columns) if i > 0 and c not in OPTIONAL_COLUMNS]
                label_idx = columns.index("label") if has_label else None
                phase_idx = columns.index("phase") if has_phase else None
                check = None if allow_out_of_range else _range_check(path, header, columns,
                                                                     ch_idx)
                frames = FrameArrays(max(capacity - lineno, 1), len(ch_idx), check)
                continue
            try:
                if len(parts) != len(columns):
                    raise ValueError(f"expected {len(columns)} columns, got {len(parts)}")
                t = float(parts[0])
                vals = [float(parts[i]) for i in ch_idx]
                if not (math.isfinite(t) and math.isfinite(sum(vals))):
                    raise ValueError("non-finite value")
                if vals and (max(vals) > F32_MAX or min(vals) < -F32_MAX):
                    raise ValueError("value beyond the float32 range")
            except ValueError as exc:
                if lenient:
                    n_skipped += 1
                    if len(skipped) < 100:
                        skipped.append(lineno)
                    continue
                raise RecordingError(f"{path}:{lineno}: malformed row: {exc}") from None
            if t < prev_t:
                n_backwards += 1
                if not backwards:
                    backwards = [lineno, prev_t, t]
            prev_t = t
            frames.append(t, vals, lineno)
            if has_label:
                lab = parts[label_idx].strip()
                labels.append(strings.setdefault(lab, lab))
            if has_phase:
                ph = parts[phase_idx].strip()
                phases.append(strings.setdefault(ph, ph))
    if columns is None:
        raise RecordingError(f"{path}: no header row 'time,<channels...>' found")
    if not len(frames):
        raise RecordingError(f"{path}: no data rows (only a header)")
    if backwards:
        raise RecordingError(backwards_message(path, *backwards, n_backwards))
    channels = tuple(c for c in columns[1:] if c not in OPTIONAL_COLUMNS)
    units = str(header.get("units", "raw"))
    if units not in UNITS:
        raise RecordingError(f"{path}: header 'units' must be one of {UNITS}, got {units!r}")
    rate = header.get("rate_hz")
    try:
        rate_hz = float(rate) if rate not in (None, "") else None
    except ValueError:
        raise RecordingError(f"{path}: header 'rate_hz' is not a number: {rate!r}") from None
    meta = {k: _parse_meta_value(v) for k, v in header.items() if k not in RESERVED_KEYS}
    if n_skipped:
        meta["skipped_lines"] = n_skipped
        meta["skipped_line_numbers"] = skipped
    times, values = frames.arrays()
    labels_t = tuple(labels) if has_label else None
    del labels
    phases_t = tuple(phases) if has_phase else None
    del phases
    return Recording(
        times=times, values=values, channels=channels, units=units,
        layout=str(header.get("layout", layout_name_for(channels))), rate_hz=rate_hz,
        labels=labels_t, phases=phases_t, meta=meta, source=str(path))


def _write_npz(rec: Recording, path: Path) -> None:
    header = {"format": FORMAT_TAG, "layout": rec.layout, "units": rec.units,
              "rate_hz": rec.rate_hz, "meta": rec.meta}
    arrays = {"times": np.asarray(rec.times, float), "values": np.asarray(rec.values, float),
              "channels": np.asarray(rec.channels, dtype=str),
              "header": np.asarray(json.dumps(header, default=str))}
    if rec.labels is not None:
        arrays["labels"] = np.asarray(rec.labels, dtype=str)
    if rec.phases is not None:
        arrays["phases"] = np.asarray(rec.phases, dtype=str)
    with atomic_output(path) as tmp:
        np.savez_compressed(tmp, **arrays)


def _read_npz(path: Path, allow_out_of_range: bool = False) -> Recording:
    try:
        with np.load(path, allow_pickle=False) as data:
            header = json.loads(str(data["header"]))
            times, values = data["times"].astype(float), data["values"].astype(float)
            channels = tuple(str(c) for c in data["channels"])
            labels = tuple(str(x) for x in data["labels"]) if "labels" in data else None
            phases = tuple(str(x) for x in data["phases"]) if "phases" in data else None
    except (OSError, ValueError, KeyError, json.JSONDecodeError, zipfile.BadZipFile,
            EOFError) as exc:
        raise RecordingError(f"{path}: not a graspsim .npz recording: {exc}") from None
    if not isinstance(header, dict):
        raise RecordingError(f"{path}: not a graspsim .npz recording: 'header' is not a JSON "
                             "object")
    if not (np.all(np.isfinite(values)) and np.all(np.isfinite(times))):
        bad = np.flatnonzero(~(np.isfinite(times) & np.all(np.isfinite(values), axis=1)))
        raise RecordingError(f"{path}: frame {int(bad[0])}: non-finite value (NaN or inf) in "
                             f"{len(bad)} frame(s)")
    if values.ndim != 2 or values.shape != (times.shape[0], len(channels)):
        raise RecordingError(f"{path}: values shape {values.shape} does not match times/channels")
    layout, meta = header.get("layout", "custom"), header.get("meta", {})
    if header.get("units", "raw") == "raw" and not allow_out_of_range:
        declared = meta.get(RAW_RANGE_KEY) if isinstance(meta, dict) else None
        try:
            bounds = raw_range_for(layout, declared, f"{path}: meta {RAW_RANGE_KEY}")
        except SpecError as exc:
            raise RecordingError(str(exc)) from None
        hit = out_of_range(values, bounds) if bounds else None
        if hit is not None:
            r, c = hit
            raise RecordingError(out_of_range_message(
                f"{path}: frame {r}", channels[c], c + 1, float(values[r, c]),
                layout if declared is None else "declared", bounds))
    return Recording(times=times, values=values, channels=channels,
                     units=header.get("units", "raw"), layout=header.get("layout", "custom"),
                     rate_hz=header.get("rate_hz"), labels=labels, phases=phases,
                     meta=header.get("meta", {}), source=str(path))


def summarize(rec: Recording) -> dict:
    """Summary of a recording: frames, channels, rate_hz, duration_s, labels (+ skipped)."""
    n = len(rec)
    duration = float(rec.times[-1] - rec.times[0]) if n > 1 else 0.0
    labels: dict[str, int] = {}
    for lab in rec.labels or ():
        labels[lab] = labels.get(lab, 0) + 1
    out = {"frames": n, "channels": list(rec.channels), "rate_hz": rec.rate_hz,
           "duration_s": round(duration, 6), "labels": labels, "units": rec.units,
           "layout": rec.layout}
    if rec.meta.get("skipped_lines"):
        out["skipped_lines"] = int(rec.meta["skipped_lines"])
    return out
