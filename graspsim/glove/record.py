"""``graspsim glove record``: frames from a serial glove into a graspsim CSV, flushed as it goes."""

from __future__ import annotations

from graspsim.errors import GloveError
from graspsim.glove.recording_io import RecordingWriter
from graspsim.glove.serial_glove import SerialGlove
from graspsim.safety import with_kept


def record(port: str, output: str, n_frames: int | None = None, seconds: float | None = None,
           baud: int = 115200, rate_hz: float | None = None, mode: str = "stream",
           timeout: float = 2.0, calibration: str | None = None) -> dict:
    """Record to ``output``; on a glove error the file keeps every frame received before it."""
    cal = None
    if calibration:
        from graspsim.glove.calibration import Calibration

        cal = Calibration.load(calibration)
    with SerialGlove(port, baud, timeout, mode, rate_hz) as glove:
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
        return {"output": output, "frames": writer.frames, "sensors": glove.n_sensors,
                "status_byte": glove.has_status, **glove.counters()}
