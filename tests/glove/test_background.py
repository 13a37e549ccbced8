"""The background reader against the emulator over a real pty: a busy consumer loses nothing."""

import time

import numpy as np
import pytest

from graspsim.errors import GloveTimeoutError
from graspsim.glove.background import BackgroundReader
from graspsim.glove.emulator import GloveEmulator
from graspsim.glove.serial_glove import SerialGlove


def _ramp(k=4000):
    return (np.arange(k)[:, None] + np.arange(22)[None]) % 250 + 2


def _busy_consumer(frames, n=2000, pause=1.5):
    """Take one frame, stay busy ``pause`` s (as a physics trial), then take ``n`` more."""
    it = iter(frames)
    got = [next(it)]
    time.sleep(pause)
    got += [next(it) for _ in range(n)]
    return got


def _contiguous(frames) -> bool:
    first = np.array([f.values[0] for f in frames], dtype=int)
    return bool(np.all(np.diff(first) % 250 == 1))  # consecutive records of the ramp


def test_a_busy_consumer_loses_records_without_the_reader_and_none_with_it():
    with GloveEmulator(_ramp(), rate_hz=1000) as emu:  # 24 kB/s: the pty fills in the pause
        with SerialGlove(emu.port) as glove:
            direct = _busy_consumer(glove)
        lost_direct = emu.overflows
    with GloveEmulator(_ramp(), rate_hz=1000) as emu:
        reader = BackgroundReader(SerialGlove(emu.port).open()).start()
        try:
            read_ahead = _busy_consumer(reader)
        finally:
            reader.close()
        lost_read_ahead = emu.overflows
    assert lost_direct > 0 and not _contiguous(direct)
    assert lost_read_ahead == 0 and _contiguous(read_ahead)
    assert [f.seq for f in read_ahead] == list(range(len(read_ahead)))


def test_the_source_error_comes_after_every_frame_received_before_it():
    with GloveEmulator(_ramp(), rate_hz=500, stall_after=0.3) as emu:
        reader = BackgroundReader(SerialGlove(emu.port, timeout=0.3).open()).start()
        got = []
        try:
            with pytest.raises(GloveTimeoutError, match="no data"):
                for frame in reader:
                    got.append(frame)
        finally:
            reader.close()
        sent = emu.sent
    assert len(got) > 50
    assert len(got) >= sent - 2  # everything streamed reached the consumer (the poll took one)
    assert _contiguous(got)


def test_close_stops_the_thread_and_releases_the_glove():
    with GloveEmulator(_ramp(), rate_hz=500) as emu:
        glove = SerialGlove(emu.port).open()
        reader = BackgroundReader(glove).start()
        next(iter(reader))
        reader.close()
        assert not reader._thread.is_alive()
        assert glove._serial is None
        reader.close()  # idempotent
