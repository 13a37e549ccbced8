"""The Kalman filter for CyberGlove streams: fit from a calibration session, filter frames."""

import json

import numpy as np
import pytest

from graspsim.cli import main
from graspsim.errors import RecordingError
from graspsim.estimate.angle_filter import filtered, fit_angle_kalman, fit_from_calibration
from graspsim.glove import synthetic as sy
from graspsim.types import GloveFrame


def test_filter_removes_white_noise_from_slow_motion():
    rng = np.random.default_rng(0)
    t = np.arange(3000) / 100.0
    truth = np.column_stack([0.5 * np.sin(0.7 * t), 0.3 * np.cos(0.4 * t)])
    hold = (t % 4) < 1.5  # where the noise is estimated from
    noisy = truth + rng.normal(0, 0.02, truth.shape)
    model = fit_angle_kalman(noisy[:2000], hold[:2000], lags=3)
    frames = (GloveFrame(float(x), i, v, ("a", "b")) for i, (x, v) in enumerate(
        zip(t[2000:], noisy[2000:], strict=True)))
    out = np.array([f.values for f in filtered(frames, model)])
    assert np.abs(out - truth[2000:]).mean() < 0.7 * np.abs(noisy[2000:] - truth[2000:]).mean()


def test_fit_from_a_synthetic_calibration_session():
    rng = np.random.default_rng(1)
    subject = sy.make_subject("k", rng)
    rec = sy.synthesize_calibration(subject, rng, rate_hz=50.0)
    model = fit_from_calibration(rec, subject.sensor.true_calibration())
    assert model.n_joints == 22 and model.lags == 3
    assert np.all(np.isfinite(model.K)) and np.all(np.diag(model.R) > 0)
    no_phase = type(rec)(rec.times, rec.values, rec.channels, rec.units, rec.layout,
                         rec.rate_hz, rec.labels, None, {}, "cal.csv")
    with pytest.raises(RecordingError, match="cal.csv"):
        fit_from_calibration(no_phase, subject.sensor.true_calibration())


def test_run_with_the_kalman_filter(capsys):
    assert main(["run", "--source", "synthetic", "--hands", "bh3", "--json", "--quiet",
                 "--filter", "kalman"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["grasps"] >= 4 and report["recognition_accuracy"] >= 0.6


def test_run_replay_with_a_filter_fitted_from_the_subjects_calibration_session(capsys):
    from graspsim.assets import data_dir

    s02 = data_dir("recordings") / "synthetic" / "s02"
    assert main(["run", "--source", f"replay:{s02 / 'cylindrical_03.csv'}", "--hands", "bh3",
                 "--json", "--quiet", "--filter", "kalman",
                 "--filter-session", str(s02 / "calibration.csv")]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["grasps"] == 1 and report["rows"][0]["recognised"] == "cylindrical"


def _calibration_in(units: str):
    rng = np.random.default_rng(1)
    subject = sy.make_subject("k", rng)
    rec = sy.synthesize_calibration(subject, rng, rate_hz=50.0)
    cal = subject.sensor.true_calibration()
    angles = cal.apply(rec.values, rec.channels)
    values = np.rad2deg(angles) if units == "deg" else angles
    return type(rec)(rec.times, values, rec.channels, units, rec.layout, rec.rate_hz,
                     rec.labels, rec.phases, {}, f"cal-{units}.csv"), cal


def test_a_calibration_session_in_degrees_fits_the_same_filter_as_in_radians():
    rad, cal = _calibration_in("rad")
    deg, _ = _calibration_in("deg")
    a, b = fit_from_calibration(rad, cal), fit_from_calibration(deg, cal)
    assert np.allclose(a.R, b.R, rtol=1e-6) and np.allclose(a.K, b.K, rtol=1e-5, atol=1e-9)


def test_the_filtered_stream_starts_at_the_first_reading_not_at_zero():
    """A filter started from zero angles would swing in from a flat hand over its first
    frames; it starts from the glove's first posture instead."""
    rng = np.random.default_rng(3)
    t = np.arange(2000) / 100.0
    truth = np.column_stack([0.8 + 0.1 * np.sin(0.7 * t), 1.1 + 0.1 * np.cos(0.4 * t)])
    noisy = truth + rng.normal(0, 0.01, truth.shape)
    model = fit_angle_kalman(noisy, (t % 4) < 1.5, lags=3)
    frames = [GloveFrame(float(x), i, v, ("a", "b")) for i, (x, v) in enumerate(
        zip(t[:20], noisy[:20], strict=True))]
    out = np.array([f.values for f in filtered(iter(frames), model)])
    assert np.array_equal(out[0], noisy[0])
    assert np.abs(out - truth[:20]).max() < 0.05  # 5 noise sigmas, never near zero
