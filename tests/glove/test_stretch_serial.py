"""Stretch-glove driver against the emulated glove on a real pty: order, faults, record."""

import threading

import numpy as np
import pytest

from graspsim.errors import GloveDisconnectedError, GloveError, GloveTimeoutError
from graspsim.glove.record import record
from graspsim.glove.recording_io import read_recording
from graspsim.glove.stretch_emulator import StretchGloveEmulator
from graspsim.glove.stretch_serial import StretchSerialGlove
from graspsim.types import STRETCH9_CHANNELS


def _ramp(k=600):
    return (np.arange(k)[:, None] * 3 + np.arange(9)[None] * 5000 + 100) % 60000


@pytest.mark.parametrize("mode", ["stream", "poll"])
def test_frames_arrive_in_order(mode):
    values = _ramp()
    with StretchGloveEmulator(values, rate_hz=1000) as emu:
        with StretchSerialGlove(emu.port, mode=mode) as glove:
            frames = glove.collect(50)
            assert glove.channels == STRETCH9_CHANNELS and glove.n_sensors == 9
    got = np.array([f.values for f in frames])
    start = int(np.flatnonzero((values == got[0]).all(axis=1))[0])
    assert np.array_equal(got, values[start:start + 50])
    assert [f.seq for f in frames] == list(range(50))


def test_corrupt_and_dropped_frames_are_resynchronised():
    rng = np.random.default_rng(3)
    with StretchGloveEmulator(_ramp(), rate_hz=2000, corrupt=0.2, drop=0.1, rng=rng) as emu:
        with StretchSerialGlove(emu.port) as glove:
            frames = glove.collect(300)
            counters = glove.counters()
    assert len(frames) == 300
    assert counters["resyncs"] > 10 and counters["seq_gaps"] >= counters["resyncs"]
    values = np.array([f.values for f in frames])
    assert np.all(np.diff(values, axis=1) % 60000 == 5000)  # every frame is a genuine one


def test_fixed_rate_and_timeout_keeps_frames():
    with StretchGloveEmulator(_ramp(), rate_hz=500, stall_after=0.2) as emu:
        with StretchSerialGlove(emu.port, timeout=0.3) as glove:
            with pytest.raises(GloveError, match="fixed 60 Hz"):
                glove.set_rate(100.0)
            with pytest.raises(GloveTimeoutError) as info:
                glove.collect(100000)
    assert 20 < len(info.value.frames) < 100000


def test_disconnect_keeps_recorded_frames(tmp_path):
    emu = StretchGloveEmulator(_ramp(), rate_hz=500).start()
    out = tmp_path / "cut.csv"
    timer = threading.Timer(0.4, emu.stop)
    timer.start()
    try:
        with pytest.raises(GloveDisconnectedError) as info:
            record(emu.port, str(out), n_frames=100000, glove="stretch")
    finally:
        timer.join()
        emu.stop()
    saved = int(str(info.value).split("; ")[-1].split()[0])
    rec = read_recording(out)
    assert len(rec) == saved > 20
    assert rec.channels == STRETCH9_CHANNELS and rec.layout == "stretch9"
    assert np.all(np.diff(rec.values, axis=1) % 60000 == 5000)


def test_wrong_device_is_a_timeout_naming_the_port():
    from graspsim.glove.emulator import GloveEmulator

    with GloveEmulator(rate_hz=100) as emu:  # a CyberGlove answers 'G' with a CyberGlove record
        with pytest.raises(GloveTimeoutError, match=emu.port):
            StretchSerialGlove(emu.port, timeout=0.3).open()
