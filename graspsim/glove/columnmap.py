"""Read third-party text recordings through a column-map YAML (see docs/recordings.md)."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

import numpy as np

from graspsim.errors import RecordingError, SpecError
from graspsim.glove.angles import to_radians
from graspsim.glove.layouts import UNITS, Layout, get_layout
from graspsim.glove.rate import rate_from_times
from graspsim.model.fields import read_yaml_mapping
from graspsim.types import Recording

_EPOCH = datetime(1970, 1, 1)
KNOWN_KEYS = {"delimiter", "header", "comment", "skip_lines", "time", "layout", "channel_names",
              "channels", "units", "scale", "ignore", "label", "phase", "meta", "n_columns"}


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
        layout = Layout(path.stem, tuple(str(n) for n in names))
    else:
        try:
            layout = get_layout(data.get("layout", "cyberglove22"))
        except Exception as exc:
            raise SpecError(path, "layout", str(exc)) from exc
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
    time = data.get("time", {}) or {}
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
    used = set(channels) | set(tcols)
    clash = used & set(ignore)
    if clash:
        raise SpecError(path, "ignore", f"column {sorted(map(str, clash))[0]} is also used")
    header = bool(data.get("header", False))
    for field, cols in (("channels", channels), ("time", tcols)):
        for c in cols:
            if not isinstance(c, int) and not (header and isinstance(c, str)):
                raise SpecError(path, field, f"column {c!r} must be an index (or a name when "
                                "header: true)")
    meta = data.get("meta") or {}
    if not isinstance(meta, dict):
        raise SpecError(path, "meta", "expected a mapping")
    return ColumnMap(
        source=str(path), delimiter=delim, header=header,
        comments=tuple(_as_list(data.get("comment", "#"))),
        skip_lines=int(data.get("skip_lines", 0)),
        time_columns=tuple(tcols), time_format=time.get("format"),
        ticks_hz=float(time["ticks_hz"]) if time.get("ticks_hz") else None,
        rate_hz=float(rate) if rate else None, layout=layout, channel_columns=tuple(channels),
        units=units, scale=float(scale), ignore=ignore, label_column=data.get("label"),
        phase_column=data.get("phase"), n_columns=data.get("n_columns"), meta=meta)


def read_with_column_map(path: str | os.PathLike, column_map, lenient: bool = False) -> Recording:
    """Read a text recording using a column map (a ColumnMap or the path of its YAML)."""
    path = Path(path)
    cmap = column_map if isinstance(column_map, ColumnMap) else load_column_map(column_map)
    names: list[str] | None = None
    n_cols = cmap.n_columns
    times_raw: list = []
    rows: list[list[float]] = []
    labels: list[str] = []
    phases: list[str] = []
    skipped: list[int] = []
    idx = None
    try:
        fh = open(path, newline="")
    except OSError as exc:
        raise RecordingError(f"{path}: cannot open: {exc}") from exc
    with fh:
        for lineno, line in enumerate(fh, start=1):
            if lineno <= cmap.skip_lines:
                continue
            text = line.strip()
            if not text or text.startswith(cmap.comments):
                continue
            parts = [p.strip() for p in text.split(cmap.delimiter)]
            if cmap.header and names is None:
                names = parts
                n_cols = len(names)
                continue
            if n_cols is None:
                n_cols = len(parts)
            if idx is None:
                idx = _resolve_columns(cmap, names, n_cols, path)
            try:
                if len(parts) != n_cols:
                    raise ValueError(f"expected {n_cols} columns, got {len(parts)}")
                vals = [float(parts[i]) for i in idx["channels"]]
                if not all(map(math.isfinite, vals)):
                    raise ValueError("non-finite channel value")
                t = _parse_time(cmap, [parts[i] for i in idx["time"]], len(rows))
            except ValueError as exc:
                if lenient:
                    skipped.append(lineno)
                    continue
                raise RecordingError(f"{path}:{lineno}: malformed line: {exc}") from None
            times_raw.append(t)
            rows.append(vals)
            if idx["label"] is not None:
                labels.append(parts[idx["label"]])
            if idx["phase"] is not None:
                phases.append(parts[idx["phase"]])
    if not rows:
        raise RecordingError(f"{path}: no data lines found (column map {cmap.source})")
    times = np.asarray(times_raw, dtype=float)
    if cmap.time_format or cmap.ticks_hz:
        times = times - times[0]
    values = np.asarray(rows, dtype=float) * cmap.scale
    units = cmap.units
    if units == "deg":
        values, units = to_radians(values, units), "rad"
    rate = cmap.rate_hz
    if rate is None:
        inferred = rate_from_times(times)
        rate = round(inferred, 3) if inferred else None
    meta = dict(cmap.meta or {})
    meta["column_map"] = cmap.source
    if skipped:
        meta["skipped_lines"] = len(skipped)
        meta["skipped_line_numbers"] = skipped[:100]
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
