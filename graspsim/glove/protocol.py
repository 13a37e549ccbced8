"""CyberGlove serial record framing: a pure, incremental parser over bytes (no I/O).

A record is a header byte (``G`` for a poll reply, ``S`` in stream mode), one byte per
sensor (1..254), an optional status byte, and a 0 terminator (facts.md section 1). The
status byte's bit 0 ("glove in") is always set while a glove is connected, so it is never 0.
A record whose terminator is missing, that holds a 0 before its end, or that starts with a
wrong header is dropped and the parser resynchronises on the next valid record. The clean
path checks whole blocks of records at once with numpy, so no Python loop runs per byte.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

HEADER_POLL = b"G"
HEADER_STREAM = b"S"
TERMINATOR = 0
CTRL_C = b"\x03"
#: Base clock of the sample-period command ``t p1 p2``: period = p1 * p2 / BASE_CLOCK_HZ.
BASE_CLOCK_HZ = 115200.0

#: Status-byte bits (bit 0 is "glove in" and always set while connected).
STATUS_GLOVE_IN = 0x01
STATUS_WRIST_BUTTON = 0x02
STATUS_LIGHT = 0x04
_SMALL_BLOCK = 8


def record_size(n_sensors: int, status: bool = False) -> int:
    """Bytes in one record: header + sensors (+ status) + terminator."""
    return n_sensors + (2 if not status else 3)


def encode_record(values, header: bytes = HEADER_STREAM, status: int | None = None) -> bytes:
    """Encode one record; raw values are clipped to 1..254 so they never look like a terminator."""
    raw = np.clip(np.rint(np.asarray(values, dtype=float)), 1, 254).astype(np.uint8).tobytes()
    tail = b"" if status is None else bytes([status or STATUS_GLOVE_IN])
    return header + raw + tail + b"\x00"


def encode_records(values: np.ndarray, header: bytes = HEADER_STREAM,
                   status: np.ndarray | None = None) -> bytes:
    """Encode many records (rows of ``values``) into one byte string."""
    raw = np.clip(np.rint(np.asarray(values, dtype=float)), 1, 254).astype(np.uint8)
    k = raw.shape[0]
    cols = [np.full((k, 1), header[0], np.uint8), raw]
    if status is not None:
        st = np.asarray(status, dtype=np.uint8).reshape(k, 1)
        cols.append(np.where(st == 0, STATUS_GLOVE_IN, st).astype(np.uint8))
    cols.append(np.zeros((k, 1), np.uint8))
    return np.hstack(cols).tobytes()


def sample_period_command(rate_hz: float) -> bytes:
    """The ``t p1 p2`` command for a sample rate (0 or inf = as fast as possible)."""
    if not rate_hz or rate_hz == float("inf"):
        return b"t 1152 0\r"
    p1 = int(round(BASE_CLOCK_HZ / rate_hz))
    p2 = 1
    while p1 > 65535:
        p1 //= 2
        p2 *= 2
    return f"t {max(p1, 1)} {p2}\r".encode()


def rate_from_period(p1: int, p2: int) -> float:
    """Sample rate (Hz) of a ``t p1 p2`` command; 0 means as fast as possible."""
    return 0.0 if p1 <= 0 or p2 <= 0 else BASE_CLOCK_HZ / (p1 * p2)


@dataclass(frozen=True)
class ParsedRecords:
    """Records decoded by one ``feed`` call: raw values (k, n) uint8, status and header bytes."""

    values: np.ndarray
    status: np.ndarray | None
    headers: np.ndarray

    def __len__(self) -> int:
        return int(self.values.shape[0])


class RecordParser:
    """Incremental record parser: ``feed(bytes)`` returns the complete valid records so far.

    Counters: ``frames`` (valid records), ``dropped`` (corrupt records discarded, estimated
    as the skipped bytes in record lengths rounded up, at least one per loss of sync), ``resyncs``
    (times sync was lost and regained), ``skipped_bytes``.
    """

    def __init__(self, n_sensors: int, status: bool = False, headers: bytes = b"GS"):
        if n_sensors < 1:
            raise ValueError("n_sensors must be positive")
        self.n_sensors = n_sensors
        self.status = status
        self.headers = bytes(headers)
        self.size = record_size(n_sensors, status)
        self._is_header = np.zeros(256, dtype=bool)
        self._is_header[list(self.headers)] = True
        self._rest = b""
        self._lost = -1  # bytes skipped since sync was lost; -1 when in sync
        self.frames = 0
        self.dropped = 0
        self.resyncs = 0
        self.skipped_bytes = 0
        self.bytes_seen = 0

    def reset(self) -> None:
        """Forget buffered bytes (counters are kept)."""
        self._rest = b""
        self._lost = -1

    @property
    def pending(self) -> int:
        """Bytes buffered, waiting for the rest of a record."""
        return len(self._rest)

    def counters(self) -> dict[str, int]:
        """The parser's counters as a dict."""
        return {"frames": self.frames, "dropped": self.dropped, "resyncs": self.resyncs,
                "skipped_bytes": self.skipped_bytes}

    def feed(self, data: bytes) -> ParsedRecords:
        """Consume bytes; return every complete, valid record they finish."""
        self.bytes_seen += len(data)
        b = self._rest + bytes(data) if self._rest else bytes(data)
        n, size = len(b), self.size
        arr = np.frombuffer(b, dtype=np.uint8)
        accepted: list[np.ndarray] = []
        pos = 0
        while True:
            if self._lost < 0:  # in sync: check whole records at once
                k = (n - pos) // size
                if k == 0:
                    break
                block = arr[pos:pos + k * size].reshape(k, size)
                if k <= _SMALL_BLOCK:  # a few records: plain byte checks are cheaper
                    good = 0
                    is_header, find = self._is_header, b.find
                    while good < k:
                        p = pos + good * size
                        if not (is_header[b[p]] and b[p + size - 1] == 0
                                and find(b"\x00", p + 1, p + size - 1) < 0):
                            break
                        good += 1
                else:
                    ok = (block[:, -1] == 0) & self._is_header[block[:, 0]]
                    ok &= (block[:, 1:-1] != 0).all(axis=1)
                    good = k if ok.all() else int(np.argmin(ok))
                if good:
                    accepted.append(block[:good])
                    pos += good * size
                if good == k:
                    break
                self._lost = 0
            pos, found = self._resync(b, pos)
            if not found:
                break
        self._rest = b[pos:]
        if not accepted:
            return ParsedRecords(np.empty((0, self.n_sensors), np.uint8),
                                 np.empty(0, np.uint8) if self.status else None,
                                 np.empty(0, np.uint8))
        rec = accepted[0] if len(accepted) == 1 else np.concatenate(accepted)
        self.frames += rec.shape[0]
        values = rec[:, 1:1 + self.n_sensors].copy()
        status = rec[:, 1 + self.n_sensors].copy() if self.status else None
        return ParsedRecords(values, status, rec[:, 0].copy())

    def _resync(self, b: bytes, pos: int) -> tuple[int, bool]:
        """Out of sync at ``pos``: skip to the next valid record; return (position, found)."""
        n, size = len(b), self.size
        p = pos
        while True:
            if p < n and not self._is_header[b[p]]:
                p = self._next_header(b, p + 1)
            if p >= n or n - p < size:
                p = min(p, n)
                self._lost += p - pos
                self.skipped_bytes += p - pos
                return p, False
            if b[p + size - 1] == 0 and b.find(b"\x00", p + 1, p + size - 1) < 0:
                skipped = self._lost + (p - pos)
                self.skipped_bytes += p - pos
                self.resyncs += 1
                self.dropped += max(1, -(-skipped // size))  # ceil
                self._lost = -1
                return p, True
            p += 1

    def _next_header(self, b: bytes, start: int) -> int:
        best = len(b)
        for h in self.headers:
            i = b.find(bytes([h]), start, best)
            if 0 <= i < best:
                best = i
        return best
