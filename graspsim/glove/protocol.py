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


class FramedRecordParser:
    """Shared block-validate / resync loop for fixed-size binary records (no I/O).

    ``feed(bytes)`` returns the complete valid records so far as ``ParsedRecords``. While in
    sync it checks whole blocks of records at once (a few by plain byte checks, many with
    numpy), accepts the good prefix and, at the first bad record, loses sync and resynchronises
    on the next candidate start whose record checks out. A subclass sets the record size and
    implements the hooks ``_valid_at`` (one record at a byte offset), ``_valid_rows`` (a (k,
    size) block -> k bools), ``_next_start`` (the next candidate record start), ``_empty`` and
    ``_decode`` (accepted rows -> ``ParsedRecords``).

    Counters: ``frames`` (valid records), ``dropped`` (corrupt records discarded, estimated
    as the skipped bytes in record lengths rounded up, at least one per loss of sync), ``resyncs``
    (times sync was lost and regained), ``skipped_bytes``, ``bytes_seen``.
    """

    def __init__(self, size: int):
        self.size = size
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

    # -- hooks -------------------------------------------------------------------------------
    def _valid_at(self, b: bytes, p: int) -> bool:
        """Whether the ``size`` bytes of ``b`` at ``p`` (all present) form a valid record."""
        raise NotImplementedError

    def _valid_rows(self, block: np.ndarray) -> np.ndarray:
        """Validity of every row of a (k, size) uint8 block, as k bools."""
        raise NotImplementedError

    def _next_start(self, b: bytes, p: int, pos: int) -> int:
        """``p`` if a record may start there, else the next such position (``len(b)`` if none).

        ``pos`` is where this resync step began (the result may keep a partial header at the
        end of ``b`` but never goes before ``pos``).
        """
        raise NotImplementedError

    def _empty(self) -> ParsedRecords:
        """The result of a ``feed`` that finished no record."""
        raise NotImplementedError

    def _decode(self, rec: np.ndarray) -> ParsedRecords:
        """Decode accepted rows (k >= 1, size) uint8 into ``ParsedRecords``."""
        raise NotImplementedError

    # -- framing -----------------------------------------------------------------------------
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
                    valid_at = self._valid_at
                    while good < k and valid_at(b, pos + good * size):
                        good += 1
                else:
                    ok = self._valid_rows(block)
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
            return self._empty()
        rec = accepted[0] if len(accepted) == 1 else np.concatenate(accepted)
        self.frames += rec.shape[0]
        return self._decode(rec)

    def _resync(self, b: bytes, pos: int) -> tuple[int, bool]:
        """Out of sync at ``pos``: skip to the next valid record; return (position, found)."""
        n, size = len(b), self.size
        p = pos
        while True:
            p = self._next_start(b, p, pos)
            if n - p < size:
                p = min(p, n)
                self._lost += p - pos
                self.skipped_bytes += p - pos
                return p, False
            if self._valid_at(b, p):
                skipped = self._lost + (p - pos)
                self.skipped_bytes += p - pos
                self.resyncs += 1
                self.dropped += max(1, -(-skipped // size))  # ceil
                self._lost = -1
                return p, True
            p += 1


class RecordParser(FramedRecordParser):
    """Incremental record parser: ``feed(bytes)`` returns the complete valid records so far.

    Counters: ``frames`` (valid records), ``dropped`` (corrupt records discarded, estimated
    as the skipped bytes in record lengths rounded up, at least one per loss of sync), ``resyncs``
    (times sync was lost and regained), ``skipped_bytes``.
    """

    def __init__(self, n_sensors: int, status: bool = False, headers: bytes = b"GS"):
        if n_sensors < 1:
            raise ValueError("n_sensors must be positive")
        super().__init__(record_size(n_sensors, status))
        self.n_sensors = n_sensors
        self.status = status
        self.headers = bytes(headers)
        self._is_header = np.zeros(256, dtype=bool)
        self._is_header[list(self.headers)] = True

    def _valid_at(self, b: bytes, p: int) -> bool:
        end = p + self.size - 1
        return (self._is_header[b[p]] and b[end] == 0
                and b.find(b"\x00", p + 1, end) < 0)

    def _valid_rows(self, block: np.ndarray) -> np.ndarray:
        ok = (block[:, -1] == 0) & self._is_header[block[:, 0]]
        ok &= (block[:, 1:-1] != 0).all(axis=1)
        return ok

    def _next_start(self, b: bytes, p: int, pos: int) -> int:
        if p < len(b) and not self._is_header[b[p]]:
            return self._next_header(b, p + 1)
        return p

    def _empty(self) -> ParsedRecords:
        return ParsedRecords(np.empty((0, self.n_sensors), np.uint8),
                             np.empty(0, np.uint8) if self.status else None,
                             np.empty(0, np.uint8))

    def _decode(self, rec: np.ndarray) -> ParsedRecords:
        values = rec[:, 1:1 + self.n_sensors].copy()
        status = rec[:, 1 + self.n_sensors].copy() if self.status else None
        return ParsedRecords(values, status, rec[:, 0].copy())

    def _next_header(self, b: bytes, start: int) -> int:
        best = len(b)
        for h in self.headers:
            i = b.find(bytes([h]), start, best)
            if 0 <= i < best:
                best = i
        return best
