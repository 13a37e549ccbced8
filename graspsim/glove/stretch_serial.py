"""Live stretch-sensing glove (seed 001) over a (Bluetooth) serial port, via pyserial.

The CyberGlove driver's connection, streaming, timeout, disconnect and ``collect`` machinery
is reused as is; only the framing differs (``stretch_protocol``), the channel layout is fixed
(``stretch9``) and the rate is the glove's fixed 60 Hz.
"""

from __future__ import annotations

import time

from graspsim.errors import GloveError, GloveTimeoutError
from graspsim.glove import stretch_protocol as sp
from graspsim.glove.layouts import STRETCH9
from graspsim.glove.serial_glove import SerialGlove


class StretchSerialGlove(SerialGlove):
    """A stretch glove on a serial port; iterate it for frames (ADC counts, stretch9 order)."""

    def _detect(self) -> None:
        """Poll one frame (``G``) to check that a stretch glove answers."""
        parser = sp.StretchFrameParser()
        self._write(sp.POLL)
        deadline = time.monotonic() + self.timeout
        seen = 0
        while time.monotonic() < deadline:
            data = self._read()
            seen += len(data)
            if len(parser.feed(data)):
                self.n_sensors, self.has_status = sp.N_CHANNELS, False
                self.channels = STRETCH9.channels
                self.parser = sp.StretchFrameParser()
                return
        raise GloveTimeoutError(f"{self.port}: no valid stretch-glove frame in reply to 'G' "
                                f"within {self.timeout:g} s ({seen} bytes received)")

    def set_rate(self, rate_hz: float) -> None:
        """The stretch glove samples at a fixed 60 Hz; any other rate is an error."""
        if abs(rate_hz - sp.RATE_HZ) > 1e-9:
            raise GloveError(f"{self.port}: the stretch glove streams at a fixed "
                             f"{sp.RATE_HZ:g} Hz, cannot set {rate_hz:g} Hz")
        self.rate_hz = rate_hz

    def counters(self) -> dict[str, int]:
        """Parser counters (frames, dropped, resyncs, skipped_bytes, seq_gaps)."""
        return self.parser.counters() if self.parser else {}
