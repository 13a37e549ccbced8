"""Frames decoded from a text recording into arrays sized by a line count, block by block.

Shared by the graspsim CSV reader and the column-map reader: a long file is never held as
Python floats, and its arrays are never grown by copying or joined at the end.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

#: Rows parsed in Python before they are packed into the preallocated arrays.
BLOCK_ROWS = 4096
#: Largest magnitude a float32 holds; a value beyond it cannot be decoded.
F32_MAX = float(np.finfo(np.float32).max)


def count_line_ends(path: Path, chunk: int = 1 << 20) -> int:
    """An upper bound on the lines in a text file (LF, CR and CRLF endings), read in chunks."""
    lf = cr = crlf = 0
    last = b""
    with open(path, "rb") as fh:
        while True:
            data = fh.read(chunk)
            if not data:
                break
            lf += data.count(b"\n")
            cr += data.count(b"\r")
            crlf += data.count(b"\r\n")
            last = data[-1:]
    return lf + cr - crlf + (last not in (b"", b"\n", b"\r"))


class FrameArrays:
    """Frames written straight into arrays preallocated from a line count: float32 values
    (frames, channels) and float64 times. Rows gather in a small Python block first, so the
    file never sits in memory as Python floats and the arrays are never copied or joined."""

    def __init__(self, capacity: int, n_channels: int, check=None):
        self.values = np.empty((capacity, n_channels), dtype=np.float32)
        self.times = np.empty(capacity, dtype=np.float64)
        self.n = 0
        self._rows: list[list[float]] = []
        self._times: list[float] = []
        self._lines: list[int] = []
        self.check = check  # called with (block of values, their line numbers)

    def append(self, t: float, row: list[float], lineno: int) -> None:
        """One frame: its time, channel values and the line it came from."""
        self._times.append(t)
        self._rows.append(row)
        self._lines.append(lineno)
        if len(self._rows) >= BLOCK_ROWS:
            self._pack()

    def _pack(self) -> None:
        k = len(self._rows)
        if not k:
            return
        if self.n + k > len(self.times):  # more lines than counted (the file grew): grow
            cap = max(self.n + k, 2 * len(self.times))
            self.values = np.concatenate([self.values[: self.n],
                                          np.empty((cap - self.n, self.values.shape[1]),
                                                   np.float32)])
            self.times = np.concatenate([self.times[: self.n], np.empty(cap - self.n)])
        self.values[self.n : self.n + k] = self._rows
        self.times[self.n : self.n + k] = self._times
        if self.check is not None:
            self.check(self.values[self.n : self.n + k], self._lines)
        self.n += k
        self._rows, self._times, self._lines = [], [], []

    def __len__(self) -> int:
        return self.n + len(self._rows)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """(times, values) trimmed in place to the frames appended."""
        self._pack()
        times, values = self.times, self.values
        self.times = self.values = None
        times.resize(self.n, refcheck=False)  # shrinks in place: no second copy
        values.resize((self.n, values.shape[1]), refcheck=False)
        return times, values
