"""Calibration: least-squares recovery of known gains, YAML round trip, per-frame apply."""

import numpy as np

from graspsim.cli import main
from graspsim.glove.calibration import Calibration
from graspsim.glove.recording_io import write_recording
from graspsim.glove.synthetic import make_subject, synthesize_calibration
from graspsim.types import CYBERGLOVE18_CHANNELS, CYBERGLOVE22_CHANNELS, GloveFrame


def test_fit_recovers_known_gains_within_2_percent():
    rng = np.random.default_rng(11)
    subject = make_subject("cal", rng)
    rec = synthesize_calibration(subject, rng, rate_hz=50, pose_error_deg=0.1)
    cal = Calibration.fit(rec)
    true = subject.sensor.true_calibration()
    assert np.all(np.abs(cal.gain / true.gain - 1) < 0.02)
    assert np.all(np.abs(cal.offset - true.offset) < 2.0)
    (target, source, k), = cal.coupling
    assert (target, source) == ("thumb.rotation", "thumb_index.abduction")
    assert abs(k - true.coupling[0][2]) < 0.1 * abs(true.coupling[0][2])
    # and calibrated angles match the true ones on fresh data
    raw = rec.values[::7]
    assert np.max(np.abs(cal.apply(raw) - true.apply(raw))) < np.deg2rad(2.0)


def test_apply_follows_the_model_written_by_hand():
    """angle = gain (raw - offset) [+ k (raw_source - offset_source)], an inverted sensor too."""
    channels = ("thumb.rotation", "thumb_index.abduction", "index.mcp")
    gain = np.array([0.01, -0.02, 0.015])  # the abduction sensor is mounted inverted
    offset = np.array([100.0, 120.0, 30.0])
    k = 0.004
    cal = Calibration(channels, gain, offset, (("thumb.rotation", "thumb_index.abduction", k),),
                      {})
    raw = np.array([[140.0, 90.0, 200.0], [100.0, 120.0, 30.0], [10.0, 250.0, 5.0]])
    expect = gain * (raw - offset)
    expect[:, 0] += k * (raw[:, 1] - offset[1])
    np.testing.assert_allclose(cal.apply(raw, channels), expect)
    np.testing.assert_allclose(cal.apply(raw[1], channels), 0.0, atol=1e-12)  # at the offsets
    np.testing.assert_allclose(cal.to_raw(expect, channels), raw)


def test_realistic_pose_error_still_close():
    rng = np.random.default_rng(12)
    subject = make_subject("cal", rng)
    cal = Calibration.fit(synthesize_calibration(subject, rng, pose_error_deg=3.0))
    assert np.median(np.abs(cal.gain / subject.sensor.true_calibration().gain - 1)) < 0.1


def test_yaml_round_trip_and_apply_18_and_frames(tmp_path):
    rng = np.random.default_rng(3)
    cal = make_subject("x", rng).sensor.true_calibration()
    back = Calibration.load(cal.save(tmp_path / "c.yaml"))
    raw = rng.integers(1, 255, (5, 22)).astype(float)
    assert np.allclose(back.apply(raw), cal.apply(raw))
    idx = [CYBERGLOVE22_CHANNELS.index(c) for c in CYBERGLOVE18_CHANNELS]
    assert np.allclose(back.apply(raw[:, idx]), cal.apply(raw)[:, idx])
    frame = back.apply_frame(GloveFrame(1.0, 4, raw[0], CYBERGLOVE22_CHANNELS))
    assert frame.units == "rad" and np.allclose(frame.values, cal.apply(raw[0]))
    assert np.allclose(cal.to_raw(cal.apply(raw)), raw)


def test_calibrate_cli(tmp_path, capsys):
    rng = np.random.default_rng(4)
    subject = make_subject("cli", rng)
    path = write_recording(synthesize_calibration(subject, rng, pose_error_deg=0.1),
                           tmp_path / "calibration.csv")
    assert main(["glove", "calibrate", str(path), "-o", str(tmp_path / "u.yaml")]) == 0
    cal = Calibration.load(tmp_path / "u.yaml")
    assert np.all(np.abs(cal.gain / subject.sensor.true_calibration().gain - 1) < 0.02)
