"""An emulated stretch-sensing glove on a pseudo-terminal (``S``, Ctrl-C, ``G``).

It reuses the CyberGlove emulator's pty, thread, pacing, stall and drop machinery and only
changes what a frame is (``stretch_protocol``) and how one is corrupted: a flipped bit (the CRC
fails), a truncated frame, a wrong header, or stray garbage bytes before a frame.
"""

from __future__ import annotations

import signal
import sys
import threading

import numpy as np

from graspsim.errors import GloveError
from graspsim.glove import stretch_protocol as sp
from graspsim.glove.emulator import GloveEmulator


def synthetic_stretch_stream(rng: np.random.Generator, seconds: float = 20.0) -> np.ndarray:
    """ADC counts of one synthetic stretch-glove subject moving freely for ``seconds``."""
    from graspsim.glove.stretch_synthetic import free_motion, make_stretch_subject, sensor_counts

    subject = make_stretch_subject("emulated", rng)
    angles = free_motion(rng, seconds, sp.RATE_HZ)
    return sensor_counts(subject, angles, rng)


class StretchGloveEmulator(GloveEmulator):
    """A stretch glove speaking the framed binary protocol on a pty; ``port`` is the device."""

    def __init__(self, values: np.ndarray | None = None, rate_hz: float = sp.RATE_HZ,
                 corrupt: float = 0.0, drop: float = 0.0, stall_after: float | None = None,
                 rng: np.random.Generator | None = None):
        self.rng = rng if rng is not None else np.random.default_rng(0)
        frames = np.asarray(values if values is not None
                            else synthetic_stretch_stream(self.rng), dtype=float)
        if frames.ndim != 2 or frames.shape[1] != sp.N_CHANNELS:
            raise GloveError(f"stretch emulator: values of shape {frames.shape}, expected "
                             f"(frames, {sp.N_CHANNELS})")
        self.frames = np.clip(np.rint(frames), 0, 65535).astype(np.uint16)
        self.sensors, self.status = sp.N_CHANNELS, False
        self._init_stream_state(rate_hz, corrupt, drop, stall_after)

    def _record(self, header: bytes) -> bytes:
        """The next frame of the data (looping), with its sequence number."""
        values = self.frames[self._index % len(self.frames)]
        seq = self._index
        self._index += 1
        return sp.encode_frame(seq, values)

    def _set_period(self, command: bytes) -> None:
        self._write(b"?")  # the stretch glove has a fixed rate: no period command

    def _corrupt(self, rec: bytes) -> bytes:
        kind = int(self.rng.integers(4))
        b = bytearray(rec)
        if kind == 0:  # one flipped bit in the body: the CRC no longer matches
            i = int(self.rng.integers(2, len(b) - 1))
            b[i] ^= 1 << int(self.rng.integers(8))
        elif kind == 1:  # a truncated frame
            b = b[:int(self.rng.integers(1, len(b) - 1))]
        elif kind == 2:  # a wrong header byte
            b[int(self.rng.integers(2))] ^= 0xFF
        else:  # stray bytes (line noise) before an intact frame
            junk = self.rng.integers(0, 256, int(self.rng.integers(1, 30))).astype(np.uint8)
            b = bytearray(junk.tobytes()) + b
        self.corrupted += 1
        return bytes(b)


def run_stretch_emulator_cli(args) -> int:
    """Foreground emulator for ``graspsim glove emulate --glove stretch``."""
    rng = np.random.default_rng(args.seed)
    values = None
    if args.recording:
        from graspsim.glove.recording_io import read_recording
        from graspsim.types import STRETCH9_CHANNELS

        rec = read_recording(args.recording)
        if rec.channels != STRETCH9_CHANNELS or rec.units != "raw":
            raise GloveError(f"{args.recording}: the stretch emulator plays raw stretch9 "
                             f"recordings only (got {rec.layout}, units {rec.units})")
        values = rec.values
    emu = StretchGloveEmulator(values, sp.RATE_HZ if args.rate is None else args.rate,
                               args.corrupt, args.drop, args.stall_after, rng)
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    with emu:
        print(emu.port, flush=True)
        print(f"emulating a stretch glove at {emu.rate_hz:g} Hz on {emu.port} (Ctrl-C to stop)",
              file=sys.stderr, flush=True)
        stop.wait(args.duration)
    print(f"sent {emu.sent} frames ({emu.corrupted} corrupted, {emu.dropped} dropped)",
          file=sys.stderr)
    return 0
