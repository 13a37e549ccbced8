"""The stretch glove's personal observation (per-trace gain from the refinement poses, one
Kalman model) and the centred Kalman fit, on a small synthetic population."""

import warnings

import numpy as np
import pytest

from graspsim.estimate import kalman
from graspsim.estimate.personal import StretchEstimator, synthetic_population
from graspsim.glove import stretch_synthetic as ss

warnings.filterwarnings("ignore", module="sklearn")


@pytest.fixture(scope="module")
def held_out():
    """Six calibration subjects; subjects 0 and 1 held out, each with a free-motion test."""
    subjects, pop = synthetic_population(8, np.random.default_rng(11))
    est = StretchEstimator().fit(pop[2:])
    tests = [ss.session_with_truth(subjects[i], np.random.default_rng(3 + i), donnings=1,
                                   cycles=0, free_s=20) for i in range(2)]
    return subjects, pop, est, tests


def _true_gain(subject, hand_length_mm):
    """The wearer's per-trace scale of the linearised observation (moment arms / hand size)."""
    return subject.arm_scale * (0.19 / subject.hand_length) * (subject.hand_length * 1e3
                                                                / hand_length_mm)


def test_wearer_gain_is_nearer_the_truth_than_no_gain(held_out):
    """Measured: 2.4 % and 1.2 % mean error against 3.9 % and 3.6 % for a gain of 1."""
    subjects, pop, est, _ = held_out
    personal = est.with_observation("personal", pop[2:])
    err, none = [], []
    for i in range(2):
        r = personal.personalise(pop[i].session)
        truth = _true_gain(subjects[i], r["hand_length_mm"])
        err.append(np.abs(r["gain"] / truth - 1).mean())
        none.append(np.abs(1 / truth - 1).mean())
    assert np.mean(err) < 0.7 * np.mean(none), (err, none)
    assert est.personalise(pop[0].session)["gain"].tolist() == [1.0] * 9  # counts: no gain


def test_personal_observation_beats_the_linearised_one_on_held_out_wearers(held_out):
    """Joint-angle MAE on the held-out wearers' free motion: measured 1.49 / 1.30 deg
    (personal) against 3.25 / 2.48 deg (linearised, per-group model, no gain)."""
    _, pop, est, tests = held_out
    mae = {}
    for mode in ("linearised", "personal"):
        e = est.with_observation(mode, pop[2:])
        mae[mode] = []
        for i, (rec, q) in enumerate(tests):
            r = e.personalise(pop[i].session)
            y = e.session_observation(rec, r["hand_length_mm"], ("free",), r["gain"])
            q_hat = e.joint_filter(r["group"]).run(y)
            mae[mode].append(np.rad2deg(np.abs(q_hat - q[np.asarray(rec.labels) == "free"])
                                        .mean()))
    assert np.mean(mae["personal"]) < 0.7 * np.mean(mae["linearised"]), mae
    assert max(mae["personal"]) < 2.5, mae
    with pytest.raises(ValueError, match="gain"):
        est.with_observation("personal", pop[2:]).observe(np.zeros((1, 9)), np.zeros(9),
                                                          np.zeros(9), 180.0)


def test_centred_kalman_follows_a_system_away_from_zero(tmp_path):
    """Angles around 1 rad, signals with an offset: the centred model is as accurate as the
    plain one on a zero-mean system, and its means survive a save/load."""
    rng = np.random.default_rng(0)
    n, d = 3000, 2
    q = 1.0 + 0.3 * ss._smooth_noise(rng, n, 60.0, 0.3, d)
    Hs = rng.normal(0, 1, (3, d))
    y = q @ Hs.T + 5.0 + 0.05 * rng.standard_normal((n, 3))
    model = kalman.fit_kalman([q[:2000]], [y[:2000]], lags=3, centre=True)
    assert np.allclose(model.q_mean, q[:2000].mean(0)) and np.allclose(model.y_mean,
                                                                       y[:2000].mean(0))
    kf = kalman.KalmanFilter(model)
    assert np.allclose(kf.x[:d] + model.q_mean, 0.0)  # starts at the zero pose
    est = kf.run(y[2000:])
    assert np.abs(est[200:] - q[2200:]).mean() < 0.05
    model.save(tmp_path / "c.npz")
    back = kalman.KalmanFilter(kalman.KalmanModel.load(tmp_path / "c.npz")).run(y[2000:])
    assert np.allclose(back, est)


def test_subject_file_carries_the_personal_observation(held_out, tmp_path):
    """personalise -> subject file (format 2) -> load: the gain and rest counts come back, and
    the stream's observation of a frame is the estimator's own."""
    import yaml

    from graspsim.errors import SpecError
    from graspsim.estimate.personal import load_subject, subject_observation, subject_yaml
    from graspsim.estimate.stretch_stream import StretchAngleStream
    from graspsim.types import STRETCH9_CHANNELS, GloveFrame

    _, pop, est, _ = held_out
    personal = est.with_observation("personal", pop[2:])
    r = personal.personalise(pop[0].session)
    data = subject_yaml(r, "s.csv", {"population": 6, "seed": 11})
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(data))
    obs = subject_observation(load_subject(path))
    assert np.allclose(obs["gain"], r["gain"], atol=1e-6)
    assert np.allclose(obs["rest_counts"], r["rest_counts"], atol=1e-3)
    assert obs["hand_length_mm"] == pytest.approx(r["hand_length_mm"], abs=0.01)
    assert obs["calibration"] == {"population": 6, "seed": 11}
    counts_file = subject_yaml(est.personalise(pop[0].session), "s.csv")
    assert counts_file["format"] == "graspsim-subject 1" and "gain" not in counts_file

    rec = pop[0].session
    frames = [GloveFrame(i / 60, i, rec.values[i], STRETCH9_CHANNELS) for i in range(300, 400)]
    stream = StretchAngleStream(personal, r["group"], zero_frames=10, personal=obs)
    list(stream(iter(frames[:11])))
    y = personal.observe(rec.values[310:311], stream.bias, obs["rest_counts"],
                         obs["hand_length_mm"], obs["gain"])
    assert np.allclose(stream.observe(rec.values[310]), y[0])
    with pytest.raises(Exception, match="gain"):
        StretchAngleStream(personal, r["group"])

    too_big = {**data["gain"], "stretch.t_ip": 2.0}
    for field, value, named in (("gain", too_big, "gain.stretch.t_ip"),
                                ("rest_counts", {"x": 1.0}, "rest_counts"),
                                ("calibration", {"population": 6}, "calibration.seed"),
                                ("format", "graspsim-subject 9", "format"),
                                ("observation", "linear", "observation")):
        bad = tmp_path / f"bad_{field}.yaml"
        bad.write_text(yaml.safe_dump({**data, field: value}))
        with pytest.raises(SpecError, match=named) as e:
            load_subject(bad)
        assert f"bad_{field}.yaml" in str(e.value)
    old = tmp_path / "old.yaml"
    old.write_text(yaml.safe_dump({**data, "format": "graspsim-subject 1"}))
    with pytest.raises(SpecError, match="format"):
        load_subject(old)  # a version-1 file claiming a personal observation
