"""Live CyberGlove driver over a serial line (pyserial): detect, poll, stream, faults.

Faults: a corrupt record is dropped and the parser resynchronises; no data for ``timeout``
seconds raises GloveTimeoutError; a vanished port raises GloveDisconnectedError. Frames
received before an error are never lost: they were already yielded, and ``collect`` attaches
them to the exception as ``exc.frames``.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
import serial

from graspsim.errors import GloveDisconnectedError, GloveError, GloveTimeoutError
from graspsim.glove import protocol
from graspsim.glove.layouts import layout_for_sensor_count
from graspsim.glove.source import GloveSource
from graspsim.types import GloveFrame

#: Bytes between header and terminator in a ``G`` reply -> (sensors, status byte present).
_REPLY_SHAPES = {18: (18, False), 19: (18, True), 22: (22, False), 23: (22, True)}


class SerialGlove(GloveSource):
    """A CyberGlove on a serial port; iterate it for frames (raw values, layout order)."""

    def __init__(self, port: str, baud: int = 115200, timeout: float = 2.0,
                 mode: str = "stream", rate_hz: float | None = None,
                 read_chunk_timeout: float = 0.02):
        if mode not in ("stream", "poll"):
            raise GloveError(f"{port}: mode must be 'stream' or 'poll', got {mode!r}")
        self.port, self.baud, self.timeout, self.mode = port, baud, timeout, mode
        self.rate_hz = rate_hz
        self._chunk_timeout = read_chunk_timeout
        self._serial: serial.Serial | None = None
        self._queue: list[GloveFrame] = []
        self._seq = 0
        self._t0 = 0.0
        self._last_data = 0.0
        self.parser: protocol.RecordParser | None = None
        self.n_sensors = 0
        self.has_status = False
        self.channels: tuple[str, ...] = ()
        self.streaming = False

    # -- connection -------------------------------------------------------------------------
    def open(self) -> SerialGlove:
        """Open the port, stop any stream, detect 18/22 sensors, set the rate, start streaming."""
        try:
            self._serial = serial.Serial(self.port, self.baud, timeout=self._chunk_timeout,
                                         write_timeout=self.timeout)
        except (serial.SerialException, OSError) as exc:
            raise GloveDisconnectedError(f"{self.port}: cannot open serial port: {exc}") from exc
        self._write(protocol.CTRL_C)
        time.sleep(0.05)
        self._drain()
        self._detect()
        if self.rate_hz is not None:
            self.set_rate(self.rate_hz)
        self._t0 = self._last_data = time.monotonic()
        if self.mode == "stream":
            self.start_stream()
        return self

    def __enter__(self) -> SerialGlove:
        return self.open() if self._serial is None else self

    def close(self) -> None:
        """Stop streaming and close the port (safe after a disconnect)."""
        if self._serial is None:
            return
        try:
            if self.streaming:
                self._serial.write(protocol.CTRL_C)
                self._serial.flush()
        except (serial.SerialException, OSError):
            pass
        try:
            self._serial.close()
        except (serial.SerialException, OSError):
            pass
        self._serial = None
        self.streaming = False

    def _write(self, data: bytes) -> None:
        try:
            self._serial.write(data)
        except (serial.SerialException, OSError) as exc:
            raise GloveDisconnectedError(f"{self.port}: write failed, glove gone: {exc}") from exc

    def _read(self) -> bytes:
        try:
            return self._serial.read(max(1, self._serial.in_waiting))
        except (serial.SerialException, OSError, TypeError) as exc:
            raise GloveDisconnectedError(
                f"{self.port}: serial port went away ({exc}); {self._seq} frames were "
                "received before it") from exc

    def _drain(self) -> None:
        end = time.monotonic() + 0.2
        while time.monotonic() < end:
            if not self._read():
                return

    def _reply(self, what: str) -> bytes:
        """Bytes up to and including the next 0 terminator (command replies)."""
        buf = bytearray()
        deadline = time.monotonic() + self.timeout
        while time.monotonic() < deadline:
            buf += self._read()
            end = buf.find(0)
            if end >= 0:
                return bytes(buf[:end + 1])
        raise GloveTimeoutError(f"{self.port}: no reply to {what} within {self.timeout:g} s "
                                f"(got {len(buf)} bytes)")

    def _detect(self) -> None:
        self._write(protocol.HEADER_POLL)
        reply = self._reply("'G' (sensor detection)")
        start = reply.find(protocol.HEADER_POLL)
        body = len(reply) - start - 2 if start >= 0 else -1
        if body not in _REPLY_SHAPES:
            raise GloveError(f"{self.port}: 'G' reply of {len(reply)} bytes is not an 18- or "
                             f"22-sensor record: {reply[:32]!r}")
        self.n_sensors, self.has_status = _REPLY_SHAPES[body]
        self.channels = layout_for_sensor_count(self.n_sensors).channels
        self.parser = protocol.RecordParser(self.n_sensors, self.has_status)

    def set_rate(self, rate_hz: float) -> None:
        """Send the sample-period command ``t p1 p2`` (not while streaming)."""
        was_streaming = self.streaming
        if was_streaming:
            self.stop_stream()
        self._write(protocol.sample_period_command(rate_hz))
        reply = self._reply("'t' (sample period)")
        if not reply.startswith(b"t"):
            raise GloveError(f"{self.port}: sample-period command refused: {reply!r}")
        self.rate_hz = rate_hz
        if was_streaming:
            self.start_stream()

    def start_stream(self) -> None:
        """Send ``S``: the glove streams records until Ctrl-C."""
        self._write(protocol.HEADER_STREAM)
        self.streaming = True
        self._last_data = time.monotonic()

    def stop_stream(self) -> None:
        """Send Ctrl-C and discard what is still in flight."""
        self._write(protocol.CTRL_C)
        self.streaming = False
        time.sleep(0.02)
        self._drain()
        self.parser.reset()
        self._queue.clear()

    # -- frames -----------------------------------------------------------------------------
    def counters(self) -> dict[str, int]:
        """Parser counters (frames, dropped, resyncs, skipped_bytes)."""
        return self.parser.counters() if self.parser else {}

    def _pump(self) -> None:
        data = self._read()
        now = time.monotonic()
        if not data:
            if now - self._last_data > self.timeout:
                raise GloveTimeoutError(
                    f"{self.port}: no data from the glove for {self.timeout:g} s; "
                    f"{self._seq} frames were received before")
            return
        parsed = self.parser.feed(data)
        if len(parsed):
            self._last_data = now
        t = now - self._t0
        for i in range(len(parsed)):
            st = int(parsed.status[i]) if parsed.status is not None else None
            self._queue.append(GloveFrame(t, self._seq, parsed.values[i].astype(float),
                                          self.channels, "raw", st))
            self._seq += 1

    def read_frame(self) -> GloveFrame:
        """The next frame; raises GloveTimeoutError / GloveDisconnectedError."""
        if self._serial is None:
            self.open()
        if self.mode == "poll" and not self._queue:
            self._write(protocol.HEADER_POLL)
            self._last_data = time.monotonic()
        while not self._queue:
            self._pump()
        return self._queue.pop(0)

    def collect(self, n_frames: int | None = None, seconds: float | None = None,
                on_frame: Callable[[GloveFrame], None] | None = None) -> list[GloveFrame]:
        """Read ``n_frames`` frames or for ``seconds``; on error ``exc.frames`` holds the rest."""
        frames: list[GloveFrame] = []
        end = time.monotonic() + seconds if seconds is not None else None
        period = 1.0 / self.rate_hz if (self.mode == "poll" and self.rate_hz) else 0.0
        try:
            while (n_frames is None or len(frames) < n_frames) and (
                    end is None or time.monotonic() < end):
                frame = self.read_frame()
                frames.append(frame)
                if on_frame is not None:
                    on_frame(frame)
                if period:
                    time.sleep(period)
        except GloveError as exc:
            exc.frames = frames
            raise
        return frames


def frames_to_array(frames: list[GloveFrame]) -> tuple[np.ndarray, np.ndarray]:
    """Stack frames into (times, values)."""
    if not frames:
        return np.empty(0), np.empty((0, 0))
    return np.array([f.time for f in frames]), np.vstack([f.values for f in frames])
