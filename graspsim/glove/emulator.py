"""An emulated CyberGlove on a pseudo-terminal: answers G, S, Ctrl-C and ``t p1 p2``.

``GloveEmulator`` runs in a thread (tests, the pipeline); ``graspsim glove emulate`` runs it
in the foreground and prints the slave device path as its first stdout line. It can corrupt
or drop records and stall, to exercise a reader's fault handling.
"""

from __future__ import annotations

import errno
import os
import select
import termios
import threading
import time
import tty

import numpy as np

from graspsim.errors import GloveError
from graspsim.glove import protocol
from graspsim.types import CYBERGLOVE18_CHANNELS, CYBERGLOVE22_CHANNELS

_MAX_FAST_RATE_HZ = 5000.0


def synthetic_stream(rng: np.random.Generator, rate_hz: float = 100.0) -> np.ndarray:
    """Raw CyberGlove-22 frames of one synthetic subject doing each grasp type once."""
    from graspsim.glove.synthetic import make_subject, synthesize_subject_set

    subject = make_subject("emulated", rng)
    trials = synthesize_subject_set(subject, 1, rng, rate_hz=min(rate_hz or 100.0, 200.0))
    return np.vstack([t.values for t in trials])


class GloveEmulator:
    """A CyberGlove speaking the serial protocol on a pty; ``port`` is the device to open."""

    def __init__(self, values: np.ndarray | None = None, sensors: int = 22,
                 rate_hz: float = 100.0, status: bool = False, corrupt: float = 0.0,
                 drop: float = 0.0, stall_after: float | None = None,
                 rng: np.random.Generator | None = None):
        if sensors not in (18, 22):
            raise GloveError(f"emulator: sensors must be 18 or 22, got {sensors}")
        self.rng = rng if rng is not None else np.random.default_rng(0)
        frames = np.asarray(values if values is not None else synthetic_stream(self.rng, rate_hz),
                            dtype=float)
        if frames.shape[1] == 22 and sensors == 18:
            keep = [CYBERGLOVE22_CHANNELS.index(c) for c in CYBERGLOVE18_CHANNELS]
            frames = frames[:, keep]
        if frames.shape[1] != sensors:
            raise GloveError(f"emulator: recording has {frames.shape[1]} channels, "
                             f"expected {sensors}")
        self.frames = np.clip(np.rint(frames), 1, 254).astype(np.uint8)
        self.sensors, self.status = sensors, status
        self._init_stream_state(rate_hz, corrupt, drop, stall_after)

    def _init_stream_state(self, rate_hz: float, corrupt: float, drop: float,
                           stall_after: float | None) -> None:
        """Stream settings, counters and the (not yet opened) pty, shared by every glove family."""
        self.rate_hz = rate_hz
        self.corrupt, self.drop, self.stall_after = corrupt, drop, stall_after
        self.port: str | None = None
        self.sent = self.corrupted = self.dropped = self.overflows = 0
        self._master = self._slave = -1
        self._thread: threading.Thread | None = None
        self._running = threading.Event()
        self._streaming = False
        self._stream_start = 0.0
        self._index = 0

    # -- lifecycle ----------------------------------------------------------------------------
    def start(self) -> GloveEmulator:
        """Open the pty and start answering in a background thread."""
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave, termios.TCSANOW)
        os.set_blocking(self._master, False)
        self.port = os.ttyname(self._slave)
        self._running.set()
        self._thread = threading.Thread(target=self._serve, name="glove-emulator", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        """Stop and close the pty: a reader sees the device disappear (like a pulled cable)."""
        self._running.clear()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._thread = None
        for fd in (self._master, self._slave):
            if fd >= 0:
                try:
                    os.close(fd)
                except OSError:
                    pass
        self._master = self._slave = -1

    def __enter__(self) -> GloveEmulator:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    # -- protocol -----------------------------------------------------------------------------
    def _record(self, header: bytes) -> bytes:
        values = self.frames[self._index % len(self.frames)]
        self._index += 1
        status = None
        if self.status:
            status = protocol.STATUS_GLOVE_IN | (protocol.STATUS_LIGHT if self._index % 200 < 100
                                                 else 0)
        return protocol.encode_record(values, header, status)

    def _corrupt(self, rec: bytes) -> bytes:
        kind = int(self.rng.integers(3))
        b = bytearray(rec)
        if kind == 0:  # a 0 inside the record
            b[int(self.rng.integers(1, len(b) - 1))] = 0
        elif kind == 1:  # short record
            cut = int(self.rng.integers(2, len(b) - 1))
            b = b[:cut] + b"\x00"
        else:  # wrong header byte
            b[0] = int(self.rng.choice([0x01, 0x7F, 0xA5, ord("x")]))
        self.corrupted += 1
        return bytes(b)

    def _write(self, data: bytes) -> None:
        try:
            os.write(self._master, data)
        except BlockingIOError:
            self.overflows += 1  # nobody reads: the glove's output is lost, as on a real line
        except OSError as exc:
            if exc.errno not in (errno.EIO, errno.EBADF):
                raise

    def _stalled(self, now: float) -> bool:
        return (self.stall_after is not None and self._streaming
                and now - self._stream_start >= self.stall_after)

    def _handle(self, data: bytes, pending: bytearray) -> None:
        for byte in data:
            if pending:
                if byte in (0x0D, 0x0A):
                    self._set_period(bytes(pending))
                    pending.clear()
                else:
                    pending.append(byte)
                continue
            if byte == ord("G"):
                if not self._stalled(time.monotonic()):
                    self._write(self._record(protocol.HEADER_POLL))
            elif byte == ord("S"):
                if not self._streaming:
                    self._streaming = True
                    self._stream_start = time.monotonic()
                    self._next = self._stream_start
            elif byte == 0x03:
                self._streaming = False
            elif byte == ord("t"):
                pending.append(byte)

    def _set_period(self, command: bytes) -> None:
        try:
            _, p1, p2 = command.decode().split()
            self.rate_hz = protocol.rate_from_period(int(p1), int(p2))
        except ValueError:
            self._write(b"?\x00")
            return
        self._write(b"t\x00")

    def _serve(self) -> None:
        pending = bytearray()
        self._next = time.monotonic()
        while self._running.is_set():
            now = time.monotonic()
            rate = self.rate_hz if self.rate_hz > 0 else _MAX_FAST_RATE_HZ
            period = 1.0 / min(rate, _MAX_FAST_RATE_HZ)
            wait = max(0.0, self._next - now) if self._streaming else 0.05
            try:
                ready, _, _ = select.select([self._master], [], [], min(wait, 0.05))
            except (OSError, ValueError):
                return
            if ready:
                try:
                    data = os.read(self._master, 4096)
                except BlockingIOError:
                    data = b""
                except OSError:
                    return
                self._handle(data, pending)
            now = time.monotonic()
            if self._streaming and now >= self._next:
                if now - self._next > 0.5:  # fell far behind (suspended): do not burst
                    self._next = now
                self._next += period
                if self._stalled(now):
                    continue
                rec = self._record(protocol.HEADER_STREAM)
                if self.drop and self.rng.random() < self.drop:
                    self.dropped += 1
                    continue
                if self.corrupt and self.rng.random() < self.corrupt:
                    rec = self._corrupt(rec)
                self._write(rec)
                self.sent += 1
