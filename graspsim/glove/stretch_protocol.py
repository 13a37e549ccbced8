"""Stretch-glove wire format (seed 001): a pure, incremental frame parser over bytes (no I/O).

A frame is 22 bytes (docs/stretch-glove.md): the header ``A5 5A``, a sequence number (uint8,
wrapping), nine ADC counts (uint16, little-endian, layout order) and a CRC-8 (polynomial 0x07,
init 0) over the sequence number and the counts. A frame whose header or CRC is wrong is
dropped and the parser resynchronises on the next header whose frame checks out. Gaps in the
sequence numbers count frames the glove sent that never arrived intact.
The host sends ``S`` to start streaming, Ctrl-C (0x03) to stop, ``G`` for one frame.
"""

from __future__ import annotations

import numpy as np

from graspsim.glove.protocol import FramedRecordParser, ParsedRecords

HEADER = b"\xa5\x5a"
N_CHANNELS = 9
FRAME_SIZE = len(HEADER) + 1 + 2 * N_CHANNELS + 1
RATE_HZ = 60.0
POLL = b"G"
START = b"S"
STOP = b"\x03"


def _crc8_table() -> np.ndarray:
    table = np.zeros(256, dtype=np.uint8)
    for i in range(256):
        c = i
        for _ in range(8):
            c = ((c << 1) ^ 0x07) & 0xFF if c & 0x80 else (c << 1) & 0xFF
        table[i] = c
    return table


CRC8_TABLE = _crc8_table()
_TABLE_BYTES = CRC8_TABLE.tobytes()


def crc8(data: bytes) -> int:
    """CRC-8 (poly 0x07, init 0, no reflection) of ``data``."""
    c = 0
    for byte in data:
        c = _TABLE_BYTES[c ^ byte]
    return c


def _crc8_rows(rows: np.ndarray) -> np.ndarray:
    """CRC-8 of every row of a (k, m) uint8 array, vectorised over rows."""
    c = np.zeros(rows.shape[0], dtype=np.uint8)
    for j in range(rows.shape[1]):
        c = CRC8_TABLE[c ^ rows[:, j]]
    return c


def encode_frame(seq: int, counts) -> bytes:
    """Encode one frame: sequence number (mod 256) and nine ADC counts (clipped to 0..65535)."""
    vals = np.clip(np.rint(np.asarray(counts, dtype=float)), 0, 65535).astype("<u2")
    if vals.shape != (N_CHANNELS,):
        raise ValueError(f"a stretch-glove frame carries {N_CHANNELS} counts, got {vals.shape}")
    body = bytes([seq % 256]) + vals.tobytes()
    return HEADER + body + bytes([crc8(body)])


def encode_frames(start_seq: int, counts: np.ndarray) -> bytes:
    """Encode many frames (rows of ``counts``) with consecutive sequence numbers."""
    vals = np.clip(np.rint(np.asarray(counts, dtype=float)), 0, 65535).astype("<u2")
    k = vals.shape[0]
    seq = ((start_seq + np.arange(k)) % 256).astype(np.uint8)[:, None]
    body = np.hstack([seq, vals.view(np.uint8).reshape(k, 2 * N_CHANNELS)])
    head = np.tile(np.frombuffer(HEADER, np.uint8), (k, 1))
    return np.hstack([head, body, _crc8_rows(body)[:, None]]).tobytes()


class StretchFrameParser(FramedRecordParser):
    """Incremental parser: ``feed(bytes)`` returns the complete valid frames so far.

    Counters: ``frames`` (valid frames), ``dropped`` (corrupt frames discarded, estimated from
    the bytes skipped, at least one per loss of sync), ``resyncs``, ``skipped_bytes`` and
    ``seq_gaps`` (frames missing by sequence number, whether corrupted or never sent).
    ``ParsedRecords.headers`` holds each frame's sequence number.
    """

    n_sensors = N_CHANNELS
    status = False

    def __init__(self) -> None:
        super().__init__(FRAME_SIZE)
        self._last_seq: int | None = None
        self.seq_gaps = 0

    def reset(self) -> None:
        """Forget buffered bytes and the last sequence number (counters are kept)."""
        super().reset()
        self._last_seq = None

    def counters(self) -> dict[str, int]:
        """The parser's counters as a dict."""
        return {**super().counters(), "seq_gaps": self.seq_gaps}

    def _valid_at(self, b: bytes, p: int) -> bool:
        return (b[p:p + 2] == HEADER
                and crc8(b[p + 2:p + FRAME_SIZE - 1]) == b[p + FRAME_SIZE - 1])

    def _valid_rows(self, block: np.ndarray) -> np.ndarray:
        ok = (block[:, 0] == HEADER[0]) & (block[:, 1] == HEADER[1])
        ok &= _crc8_rows(block[:, 2:-1]) == block[:, -1]
        return ok

    def _next_start(self, b: bytes, p: int, pos: int) -> int:
        if b[p:p + 2] == HEADER:
            return p
        n = len(b)
        i = b.find(HEADER, p + 1)
        p = n if i < 0 else i
        if p == n and n - 1 >= pos and b.endswith(HEADER[:1]):
            p = n - 1  # keep a trailing A5: it may start the next header
        return p

    def _empty(self) -> ParsedRecords:
        return ParsedRecords(np.empty((0, N_CHANNELS), np.uint16), None, np.empty(0, np.uint8))

    def _decode(self, rec: np.ndarray) -> ParsedRecords:
        seq = rec[:, 2].copy()
        self._count_gaps(seq)
        values = np.ascontiguousarray(rec[:, 3:3 + 2 * N_CHANNELS]).view("<u2").astype(np.uint16)
        return ParsedRecords(values.reshape(-1, N_CHANNELS), None, seq)

    def _count_gaps(self, seq: np.ndarray) -> None:
        s = seq.astype(np.int64)
        if self._last_seq is not None:
            s = np.concatenate([[self._last_seq], s])
        if s.size > 1:
            self.seq_gaps += int(((np.diff(s) - 1) % 256).sum())
        self._last_seq = int(s[-1])
