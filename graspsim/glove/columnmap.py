"""Read third-party text recordings through a column-map YAML (see docs/recordings.md)."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

import numpy as np

from graspsim.errors import RecordingError, SpecError
from graspsim.glove.frames import F32_MAX, FrameArrays, count_line_ends
from graspsim.glove.layouts import (
    UNITS,
    Layout,
    get_layout,
    out_of_range,
    out_of_range_message,
    parse_raw_range,
)
from graspsim.glove.rate import backwards_message, rate_from_times
from graspsim.glove.textio import not_utf8
from graspsim.model.fields import read_yaml_mapping
from graspsim.types import Recording

_EPOCH = datetime(1970, 1, 1)
KNOWN_KEYS = {"delimiter", "header", "comment", "skip_lines", "time", "layout", "channel_names",
              "channels", "units", "scale", "ignore", "label", "phase", "meta", "n_columns",
              "raw_range"}


@dataclass(frozen=True)
class ColumnMap:
    """How to read a third-party text recording: delimiter, header, time, channels, units."""

    source: str
    delimiter: str | None  # None = any run of whitespace
    header: bool
    comments: tuple[str, ...]
    skip_lines: int
    time_columns: tuple  # column indices or names; empty = use rate_hz
    time_format: str | None
    ticks_hz: float | None
    rate_hz: float | None
    layout: Layout
    channel_columns: tuple
    units: str
    scale: float
    ignore: tuple
    label_column: object = None
    phase_column: object = None
    n_columns: int | None = None
    meta: dict | None = None


def _flag(path, data: dict, key: str, default: bool) -> bool:
    value = data.get(key, default)
    if not isinstance(value, bool):
        raise SpecError(path, key, f"expected true or false, got {value!r}")
    return value


def _count(path, where: str, value, minimum: int):
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise SpecError(path, where, f"expected a whole number >= {minimum}, got {value!r}")
    return value


def _rate(path, where: str, value):
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
            math.isfinite(value) and value > 0):
        raise SpecError(path, where, f"expected a number > 0 (Hz), got {value!r}")
    return float(value)


def _column(path, where: str, value, header: bool):
    if isinstance(value, bool) or not isinstance(value, (int, str)) or (
            isinstance(value, str) and not value.strip()):
        raise SpecError(path, where, f"expected a column index (or a header name), got "
                        f"{value!r}")
    if isinstance(value, int) and value < 0:
        raise SpecError(path, where, f"column indices count from 0, got {value}")
    if isinstance(value, str) and not header:
        raise SpecError(path, where, f"column {value!r} must be an index (or a name when "
                        "header: true)")
    return value


def _as_list(value) -> list:
    if value is None:
        return []
    return list(value) if isinstance(value, (list, tuple)) else [value]


def load_column_map(path: str | os.PathLike) -> ColumnMap:
    """Load and validate a column-map YAML file."""
    path = Path(path)
    data = read_yaml_mapping(path, "column map")
    unknown = set(data) - KNOWN_KEYS
    if unknown:
        raise SpecError(path, sorted(unknown)[0], f"unknown key (known: {sorted(KNOWN_KEYS)})")
    delim = data.get("delimiter", ",")
    if delim in ("whitespace", "space", None, " "):
        delim = None
    elif delim in ("tab", "\\t"):
        delim = "\t"
    elif not isinstance(delim, str) or len(delim) != 1:
        raise SpecError(path, "delimiter", "expected 'whitespace', 'tab' or a single character")
    if "channel_names" in data:
        names = data["channel_names"]
        if not isinstance(names, list) or not names:
            raise SpecError(path, "channel_names", "expected a list of channel names")
        dup = sorted({str(n) for n in names if [str(m) for m in names].count(str(n)) > 1})
        if dup:
            raise SpecError(path, "channel_names", f"duplicate channel name {dup[0]!r}")
        layout = Layout(path.stem, tuple(str(n) for n in names))
    else:
        try:
            layout = get_layout(data.get("layout", "cyberglove22"))
        except Exception as exc:
            raise SpecError(path, "layout", str(exc)) from exc
    if data.get("raw_range") is not None:  # the glove's own sensor range (e.g. [0, 1000])
        import dataclasses

        layout = dataclasses.replace(layout, raw_range=parse_raw_range(
            data["raw_range"], f"{path}: raw_range"))
    channels = _as_list(data.get("channels"))
    if len(channels) != len(layout):
        raise SpecError(path, "channels", f"expected {len(layout)} columns (layout "
                        f"{layout.name}), got {len(channels)}")
    units, scale = data.get("units", "raw"), data.get("scale", 1.0)
    if isinstance(units, (int, float)):
        units, scale = "rad", float(units)
    if units not in UNITS:
        raise SpecError(path, "units", f"expected one of {UNITS} or a number, got {units!r}")
    if not isinstance(scale, (int, float)) or not math.isfinite(scale):
        raise SpecError(path, "scale", "expected a number")
    time = data.get("time")
    if time is None:
        time = {}
    if isinstance(time, (int, str)):
        time = {"column": time}
    if not isinstance(time, dict):
        raise SpecError(path, "time",
                        "expected a mapping (column/columns, format, ticks_hz, rate_hz)")
    tcols = _as_list(time.get("columns", time.get("column")))
    rate = time.get("rate_hz")
    if not tcols and not rate:
        raise SpecError(path, "time", "give time.column(s) or time.rate_hz")
    if len(tcols) > 1 and not time.get("format"):
        raise SpecError(path, "time.format", "several time columns need a strptime format")
    ignore = tuple(_as_list(data.get("ignore")))
    header = _flag(path, data, "header", False)
    for field, cols in (("channels", channels), ("time", tcols), ("ignore", list(ignore))):
        for i, c in enumerate(cols):
            _column(path, f"{field}[{i}]", c, header)
    label_col, phase_col = data.get("label"), data.get("phase")
    for field, col in (("label", label_col), ("phase", phase_col)):
        if col is not None:
            _column(path, field, col, header)
    seen: dict = {}
    for field, cols in (("channels", channels), ("time", tcols),
                        ("label", [label_col] if label_col is not None else []),
                        ("phase", [phase_col] if phase_col is not None else [])):
        for c in cols:
            if c in seen:
                raise SpecError(path, field, f"column {c!r} is used twice (also in "
                                f"{seen[c]})")
            seen[c] = field
    clash = [c for c in ignore if c in seen]
    if clash:
        raise SpecError(path, "ignore", f"column {clash[0]} is also used")
    comments = _as_list(data.get("comment", "#"))
    if not all(isinstance(c, str) and c for c in comments):
        raise SpecError(path, "comment", f"expected a comment prefix string (or a list), got "
                        f"{data.get('comment')!r}")
    skip = _count(path, "skip_lines", data.get("skip_lines", 0), 0)
    n_columns = data.get("n_columns")
    if n_columns is not None:
        _count(path, "n_columns", n_columns, 1)
    fmt = time.get("format")
    if fmt is not None and not (isinstance(fmt, str) and fmt):
        raise SpecError(path, "time.format", f"expected a strptime format string, got {fmt!r}")
    rate = _rate(path, "time.rate_hz", rate)
    ticks = _rate(path, "time.ticks_hz", time.get("ticks_hz"))
    meta = data.get("meta") or {}
    if not isinstance(meta, dict):
        raise SpecError(path, "meta", "expected a mapping")
    return ColumnMap(
        source=str(path), delimiter=delim, header=header, comments=tuple(comments),
        skip_lines=skip, time_columns=tuple(tcols), time_format=fmt, ticks_hz=ticks,
        rate_hz=rate, layout=layout, channel_columns=tuple(channels),
        units=units, scale=float(scale), ignore=ignore, label_column=label_col,
        phase_column=phase_col, n_columns=n_columns, meta=meta)


def _range_check(path: Path, cmap: ColumnMap, columns: list[int], bounds):
    """Raw values against the layout's (or the map's ``raw_range``), per parsed block."""
    def check(block: np.ndarray, lines: list[int]) -> None:
        hit = out_of_range(block, bounds)
        if hit is not None:
            r, c = hit
            raise RecordingError(out_of_range_message(
                f"{path}:{lines[r]}", cmap.layout.channels[c], columns[c] + 1,
                float(block[r, c]), cmap.layout.name, bounds))
    return check


def read_with_column_map(path: str | os.PathLike, column_map, lenient: bool = False,
                         allow_out_of_range: bool = False) -> Recording:
    """Read a text recording using a column map (a ColumnMap or the path of its YAML)."""
    path = Path(path)
    cmap = column_map if isinstance(column_map, ColumnMap) else load_column_map(column_map)
    names: list[str] | None = None
    n_cols = cmap.n_columns
    labels: list[str] = []
    phases: list[str] = []
    strings: dict[str, str] = {}  # one object per distinct label/phase, not one per frame
    skipped: list[int] = []
    n_skipped = 0
    idx = None
    bounds = cmap.layout.raw_range if cmap.units == "raw" and not allow_out_of_range else None
    prev_t, backwards, n_backwards = -math.inf, [], 0
    try:  # a BOM (Excel) is fine; bytes that are not UTF-8 are caught per line below
        frames = FrameArrays(max(count_line_ends(path), 1), len(cmap.layout.channels))
        fh = open(path, newline="", encoding="utf-8-sig", errors="surrogateescape")
    except OSError as exc:
        raise RecordingError(f"{path}: cannot open: {exc}") from exc
    with fh:
        for lineno, line in enumerate(fh, start=1):
            if lineno <= cmap.skip_lines:
                continue
            bad = not_utf8(line)
            if bad is not None:
                if lenient and not (cmap.header and names is None):
                    n_skipped += 1
                    if len(skipped) < 100:
                        skipped.append(lineno)
                    continue
                raise RecordingError(f"{path}:{lineno}: not UTF-8 text (byte 0x{bad:02x})")
            text = line.strip()
            if not text or text.startswith(cmap.comments):
                continue
            parts = [p.strip() for p in text.split(cmap.delimiter)]
            if cmap.header and names is None:
                names = parts
                n_cols = len(names)
                dup = sorted({n for n in names if names.count(n) > 1})
                if dup:
                    raise RecordingError(f"{path}:{lineno}: duplicate column {dup[0]!r} in the "
                                         "header")
                continue
            if n_cols is None:
                n_cols = len(parts)
            if idx is None:
                idx = _resolve_columns(cmap, names, n_cols, path)
                if bounds is not None:
                    frames.check = _range_check(path, cmap, idx["channels"], bounds)
            try:
                if len(parts) != n_cols:
                    raise ValueError(f"expected {n_cols} columns, got {len(parts)}")
                vals = [float(parts[i]) for i in idx["channels"]]
                if not all(map(math.isfinite, vals)):
                    raise ValueError("non-finite channel value")
                if vals and max(abs(v * cmap.scale) for v in vals) > F32_MAX:
                    raise ValueError("value beyond the float32 range")
                t = _parse_time(cmap, [parts[i] for i in idx["time"]], len(frames))
            except ValueError as exc:
                if lenient:
                    n_skipped += 1
                    if len(skipped) < 100:
                        skipped.append(lineno)
                    continue
                raise RecordingError(f"{path}:{lineno}: malformed line: {exc}") from None
            if t < prev_t:
                n_backwards += 1
                backwards = backwards or [lineno, prev_t, t]
            prev_t = t
            frames.append(t, [v * cmap.scale for v in vals] if cmap.scale != 1 else vals,
                          lineno)
            if idx["label"] is not None:
                labels.append(strings.setdefault(parts[idx["label"]], parts[idx["label"]]))
            if idx["phase"] is not None:
                phases.append(strings.setdefault(parts[idx["phase"]], parts[idx["phase"]]))
    if not len(frames):
        raise RecordingError(f"{path}: no data lines found (column map {cmap.source})")
    if backwards:
        raise RecordingError(backwards_message(path, *backwards, n_backwards))
    times, values = frames.arrays()
    if cmap.time_format or cmap.ticks_hz:
        times -= times[0]
    units = cmap.units
    if units == "deg":  # in place: no second frames-sized array
        np.deg2rad(values, out=values)
        units = "rad"
    rate = cmap.rate_hz
    if rate is None:
        inferred = rate_from_times(times)
        rate = round(inferred, 3) if inferred else None
    meta = dict(cmap.meta or {})
    meta["column_map"] = cmap.source
    if n_skipped:
        meta["skipped_lines"] = n_skipped
        meta["skipped_line_numbers"] = skipped
    return Recording(times=times, values=values, channels=cmap.layout.channels, units=units,
                     layout=cmap.layout.name, rate_hz=rate,
                     labels=tuple(labels) if idx["label"] is not None else None,
                     phases=tuple(phases) if idx["phase"] is not None else None,
                     meta=meta, source=str(path))


def _resolve_columns(cmap: ColumnMap, names, n_cols: int, path: Path) -> dict:
    def one(col, field):
        if isinstance(col, str):
            if names is None or col not in names:
                raise SpecError(cmap.source, field, f"column {col!r} not in the header of {path}")
            return names.index(col)
        if not -n_cols <= col < n_cols:
            raise SpecError(cmap.source, field, f"column {col} out of range: {path} has "
                            f"{n_cols} columns")
        return col % n_cols

    return {"channels": [one(c, "channels") for c in cmap.channel_columns],
            "time": [one(c, "time") for c in cmap.time_columns],
            "label": one(cmap.label_column, "label") if cmap.label_column is not None else None,
            "phase": one(cmap.phase_column, "phase") if cmap.phase_column is not None else None}


def _parse_time(cmap: ColumnMap, fields: list[str], index: int) -> float:
    if not fields:
        return index / cmap.rate_hz
    if cmap.time_format:
        stamp = datetime.strptime(" ".join(fields), cmap.time_format)
        return (stamp.replace(tzinfo=None) - _EPOCH).total_seconds()
    value = float(fields[0])
    if not math.isfinite(value):
        raise ValueError("non-finite time")
    return value / cmap.ticks_hz if cmap.ticks_hz else value
