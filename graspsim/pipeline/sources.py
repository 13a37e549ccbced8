"""Glove sources a pipeline session reads: replayed files, a serial glove, an emulator, synthetic.

``open_source("replay:FILE" | "serial:PORT" | "emulate" | "synthetic")`` returns a
:class:`SessionSource`: the frames, their channels, rate and units, the calibration to
apply, whether to pace in real time, and what each replayed file is known to hold.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from graspsim.errors import GraspSimError
from graspsim.glove.background import BackgroundReader
from graspsim.types import GloveFrame

SOURCE_KINDS = ("replay", "serial", "emulate", "synthetic")


@dataclass
class SessionSource:
    """Frames plus what a session needs to interpret them."""

    name: str
    frames: Iterator[GloveFrame]
    channels: tuple[str, ...]
    rate_hz: float
    units: str
    calibration: object | None
    realtime: bool
    label: str | None = None
    object: str | None = None
    closers: list = field(default_factory=list)
    labels: tuple[str, ...] | None = None  # per-frame truth of a multi-grasp stream

    def close(self) -> None:
        """Release the glove, emulator or file behind this source."""
        for close in self.closers:
            close()
        self.closers.clear()


def replay_source(path: str | Path, column_map=None, calibration=None,
                  allow_out_of_range: bool = False) -> SessionSource:
    """A recorded file, replayed as fast as possible (labels and object from the file)."""
    from graspsim.glove.loading import load_recording_with_calibration
    from graspsim.glove.rate import sample_rate
    from graspsim.glove.source import RecordingSource

    rec, cal = load_recording_with_calibration(path, column_map, calibration,
                                               allow_out_of_range)
    label = rec.meta.get("grasp_type") or (rec.labels[-1] if rec.labels else None)
    return SessionSource(str(path), iter(RecordingSource(rec)), rec.channels,
                         sample_rate(rec), rec.units, cal, False, label, rec.meta.get("object"))


def serial_source(port: str, baud: int = 115200, calibration=None, rate_hz: float = 100.0,
                  seconds: float | None = None) -> SessionSource:
    """A live glove on a serial port, paced in real time by the glove itself."""
    from graspsim.glove.calibration import Calibration
    from graspsim.glove.serial_glove import SerialGlove

    if calibration is None:
        raise GraspSimError(f"{port}: a live glove needs --calibration (graspsim glove calibrate)")
    glove = SerialGlove(port, baud=baud, rate_hz=rate_hz).open()
    reader = BackgroundReader(glove).start()  # the glove streams on while a trial runs
    frames = _timed(iter(reader), seconds)
    return SessionSource(f"serial:{port}", frames, tuple(glove.channels), rate_hz, "raw",
                         Calibration.load(calibration), False, closers=[reader.close])


def _timed(frames: Iterator[GloveFrame], seconds: float | None) -> Iterator[GloveFrame]:
    if seconds is None:
        yield from frames
        return
    start = None
    for frame in frames:
        start = frame.time if start is None else start
        if frame.time - start > seconds:
            return
        yield frame


def emulate_source(seed: int = 0, rate_hz: float = 100.0, baud: int = 115200,
                   seconds: float | None = None, trials: int = 1,
                   speed: float = 1.0) -> SessionSource:
    """An emulated glove on a pseudo-terminal playing a synthetic subject, read over serial.

    ``speed`` > 1 streams the ``rate_hz`` data faster than real time (for tests); the session
    still reads it as ``rate_hz`` data.
    """
    from graspsim.glove.emulator import GloveEmulator
    from graspsim.glove.serial_glove import SerialGlove
    from graspsim.glove.synthetic import make_subject, synthesize_subject_set

    rng = np.random.default_rng(seed)
    subject = make_subject("emulated", rng)
    recs = synthesize_subject_set(subject, trials, rng, rate_hz=rate_hz)
    values = np.vstack([r.values for r in recs])
    emulator = GloveEmulator(values=values, sensors=22, rate_hz=rate_hz * speed, rng=rng).start()
    glove = SerialGlove(emulator.port, baud=baud, rate_hz=rate_hz * speed).open()
    reader = BackgroundReader(glove).start()
    if seconds is None:  # the emulator loops its data: stop after one pass
        frames = itertools.islice(_until_stall(reader), len(values))
    else:
        frames = _timed(_until_stall(reader), seconds)
    # per-frame truth, exact while no record is lost on the line: the emulator drops none
    # unless told to, and the reader drains the line while a trial runs
    labels = tuple(label for r in recs for label in r.labels)
    return SessionSource(f"emulate:{emulator.port}", frames, tuple(glove.channels), rate_hz,
                         "raw", subject.sensor.true_calibration(), False,
                         closers=[reader.close, emulator.stop], labels=labels)


def _until_stall(frames) -> Iterator[GloveFrame]:
    from graspsim.errors import GloveTimeoutError

    try:
        yield from frames
    except GloveTimeoutError:
        return


def synthetic_source(seed: int = 0, rate_hz: float = 50.0, trials: int = 1) -> SessionSource:
    """A generated subject performing every grasp type, replayed without a glove."""
    from graspsim.glove.synthetic import make_subject, synthesize_subject_set

    rng = np.random.default_rng(seed)
    subject = make_subject("synthetic", rng)
    recs = synthesize_subject_set(subject, trials, rng, rate_hz=rate_hz)
    values = np.vstack([r.values for r in recs])
    times = np.arange(len(values)) / rate_hz
    channels = recs[0].channels
    frames = (GloveFrame(float(t), i, v, channels, "raw")
              for i, (t, v) in enumerate(zip(times, values, strict=True)))
    labels = tuple(label for r in recs for label in r.labels)
    return SessionSource("synthetic", frames, channels, rate_hz, "raw",
                         subject.sensor.true_calibration(), False, labels=labels)


def open_source(spec: str, column_map=None, calibration=None, baud: int = 115200,
                seed: int = 0, seconds: float | None = None,
                allow_out_of_range: bool = False) -> SessionSource:
    """Parse ``replay:FILE``, ``serial:PORT``, ``emulate`` or ``synthetic`` and open it.

    The stretch glove's sources are opened by ``pipeline.stretch_source.open_stretch_source``.
    """
    kind, _, arg = spec.partition(":")
    if kind == "replay":
        if not arg:
            raise GraspSimError("--source replay:FILE needs a file")
        return replay_source(arg, column_map, calibration, allow_out_of_range)
    if kind == "serial":
        if not arg:
            raise GraspSimError("--source serial:PORT needs a port")
        return serial_source(arg, baud, calibration, seconds=seconds)
    if kind == "emulate":
        return emulate_source(seed, baud=baud, seconds=seconds)
    if kind == "synthetic":
        return synthetic_source(seed)
    raise GraspSimError(f"--source {spec!r}: expected one of replay:FILE, serial:PORT, "
                        "emulate, synthetic")
