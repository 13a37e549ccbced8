"""Live driver against the emulator over a real pty: poll, stream, rate, faults."""

import numpy as np
import pytest

from graspsim.errors import GloveDisconnectedError, GloveTimeoutError
from graspsim.glove.emulator import GloveEmulator
from graspsim.glove.record import record
from graspsim.glove.recording_io import read_recording
from graspsim.glove.serial_glove import SerialGlove
from graspsim.types import CYBERGLOVE18_CHANNELS, CYBERGLOVE22_CHANNELS


def _ramp(n_sensors, k=400):
    return (np.arange(k)[:, None] + np.arange(n_sensors)[None]) % 250 + 2


@pytest.mark.parametrize("sensors,channels", [(18, CYBERGLOVE18_CHANNELS),
                                              (22, CYBERGLOVE22_CHANNELS)])
@pytest.mark.parametrize("mode", ["stream", "poll"])
def test_frames_arrive_in_order_with_detected_layout(sensors, channels, mode):
    values = _ramp(sensors)
    with GloveEmulator(values, sensors=sensors, rate_hz=1000) as emu:
        with SerialGlove(emu.port, mode=mode, timeout=2.0) as glove:
            frames = glove.collect(40)
            assert glove.n_sensors == sensors and glove.channels == channels
    got = np.array([f.values for f in frames])
    # the detection poll consumed record 0; after it, records follow the recording in order
    start = int(got[0, 0]) - 2
    assert np.array_equal(got, values[start:start + 40])
    assert [f.seq for f in frames] == list(range(40))
    assert all(f.units == "raw" and f.status is None for f in frames)


def test_rate_command_and_status_byte():
    with GloveEmulator(_ramp(22), sensors=22, rate_hz=50, status=True) as emu:
        with SerialGlove(emu.port, rate_hz=400.0) as glove:
            assert glove.has_status
            frames = glove.collect(20)
            assert abs(emu.rate_hz - 115200 / 288) < 1e-6  # t 288 1
    assert all(f.status & 1 for f in frames)


def test_corrupt_and_dropped_records_are_resynchronised():
    rng = np.random.default_rng(5)
    with GloveEmulator(_ramp(22), rate_hz=2000, corrupt=0.2, drop=0.1, rng=rng) as emu:
        with SerialGlove(emu.port) as glove:
            frames = glove.collect(300)
            counters = glove.counters()
    assert len(frames) == 300
    assert counters["resyncs"] > 10 and counters["dropped"] >= counters["resyncs"]
    values = np.array([f.values for f in frames])
    # every frame delivered is a genuine record of the recording (a ramp across sensors)
    assert np.all(np.diff(values, axis=1) % 250 == 1)


def test_timeout_keeps_frames_received_before():
    with GloveEmulator(_ramp(22), rate_hz=500, stall_after=0.2) as emu:
        with SerialGlove(emu.port, timeout=0.3) as glove:
            with pytest.raises(GloveTimeoutError) as info:
                glove.collect(100000)
    assert 20 < len(info.value.frames) < 100000
    assert "no data" in str(info.value)


def test_disconnect_keeps_frames_and_recording_is_flushed(tmp_path):
    import threading

    emu = GloveEmulator(_ramp(22), rate_hz=500).start()
    out = tmp_path / "cut.csv"
    timer = threading.Timer(0.4, emu.stop)  # the cable is pulled (master side closed)
    timer.start()
    try:
        with pytest.raises(GloveDisconnectedError) as info:
            record(emu.port, str(out), n_frames=100000, timeout=2.0)
    finally:
        timer.join()
        emu.stop()
    saved = int(str(info.value).split("; ")[-1].split()[0])
    rec = read_recording(out)
    assert len(rec) == saved > 20
    assert rec.channels == CYBERGLOVE22_CHANNELS


def test_disconnect_during_iteration():
    emu = GloveEmulator(_ramp(22), rate_hz=500).start()
    received = []
    with SerialGlove(emu.port) as glove:
        with pytest.raises(GloveDisconnectedError):
            for frame in glove:
                received.append(frame)
                if len(received) == 30:
                    emu.stop()
    assert len(received) >= 30
