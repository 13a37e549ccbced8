"""``graspsim glove record``: frames from a serial glove into a graspsim CSV, flushed as it goes."""

from __future__ import annotations

from graspsim.errors import GloveError
from graspsim.glove.recording_io import RecordingWriter
from graspsim.glove.serial_glove import SerialGlove
from graspsim.safety import with_kept


def record(port: str, output: str, n_frames: int | None = None, seconds: float | None = None,
           baud: int = 115200, rate_hz: float | None = None, mode: str = "stream",
           timeout: float = 2.0, calibration: str | None = None, glove: str = "cyberglove") -> dict:
    """Record to ``output``; on a glove error the file keeps every frame received before it.

    ``glove`` is ``cyberglove`` or ``stretch`` (the stretch-sensing glove of seed 001).
    """
    cal = None
    if calibration:
        from graspsim.glove.calibration import Calibration

        cal = Calibration.load(calibration)
    driver = serial_driver(glove)
    with driver(port, baud, timeout, mode, rate_hz) as glove:
        meta = {"port": port, "sensors": glove.n_sensors}
        # flushed every frame: a human recording cannot be redone, and a kill keeps it all
        with RecordingWriter(output, glove.channels, units="rad" if cal else "raw",
                             rate_hz=rate_hz, meta=meta, flush_every=1) as writer:
            def sink(frame):
                values = cal.apply(frame.values, frame.channels) if cal else frame.values
                writer.write_frame(frame.time, values)

            try:
                glove.collect(n_frames, seconds, on_frame=sink)
            except GloveError as exc:
                writer.close()
                raise type(exc)(f"{exc}; {writer.frames} frames saved to {output}") from exc
            except KeyboardInterrupt as exc:  # Ctrl-C, SIGTERM, SIGHUP
                writer.close()
                raise with_kept(exc, f"kept {writer.frames} frames in {output}") from exc
        counters = glove.counters()
        # the parser's frame count includes frames parsed but not yet consumed: report both
        counters["parsed_frames"] = counters.pop("frames", writer.frames)
        return {"output": output, "frames": writer.frames, "sensors": glove.n_sensors,
                "status_byte": glove.has_status, **counters}


def serial_driver(glove: str) -> type[SerialGlove]:
    """The serial driver class of a glove family (``cyberglove`` or ``stretch``)."""
    if glove == "cyberglove":
        return SerialGlove
    if glove == "stretch":
        from graspsim.glove.stretch_serial import StretchSerialGlove

        return StretchSerialGlove
    raise GloveError(f"unknown glove family {glove!r} (known: cyberglove, stretch)")
