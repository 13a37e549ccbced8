"""Seed 001 estimation on small synthetic populations: GP bones, refinement, Kalman, thumb, FK."""

import warnings

import numpy as np
import pytest

from graspsim.errors import RecordingError
from graspsim.estimate import bones, kalman, refine, thumb
from graspsim.estimate.personal import StretchEstimator, synthetic_population
from graspsim.glove import stretch_synthetic as ss
from graspsim.hands.hand10 import FingertipModel, fingertip_positions

warnings.filterwarnings("ignore", module="sklearn")


@pytest.fixture(scope="module")
def population():
    return synthetic_population(8, np.random.default_rng(11))


def test_gp_beats_the_population_mean_on_held_out_subjects(population):
    subjects, pop = population
    X = np.array([bones.initial_signal(p.session) for p in pop])
    Y = np.array([p.bones_mm for p in pop])
    pred, std = bones.leave_one_out(X, Y)
    mean_only = np.mean([np.abs(Y[i] - np.delete(Y, i, 0).mean(0)).mean() for i in range(8)])
    assert np.abs(pred - Y).mean() < 0.8 * mean_only
    assert np.all(std > 0)


def test_refinement_moves_toward_the_truth_and_shrinks_covariance(population):
    _, pop = population
    est = StretchEstimator().fit(pop[1:])
    x0 = est.initial_bones(pop[0].session)
    samples = ss_samples = pop[0].session.values[np.isin(np.asarray(pop[0].session.labels),
                                                          list(ss.REFINEMENT_POSES))]
    traj, P = refine.refine(x0, np.diag(est.prior_var_), ss_samples, est.likelihood_)
    assert traj.shape == (len(samples), 10) and np.all(np.isfinite(traj))
    assert np.trace(P) < np.trace(np.diag(est.prior_var_))
    # the literal recursion believes every sample: its covariance collapses much further
    _, P_lit = refine.refine(x0, np.diag(est.prior_var_), samples, est.likelihood_,
                             subject_bias=False)
    assert np.trace(P_lit) < np.trace(P)


def test_refined_bones_of_held_out_subjects_are_nearer_their_true_lengths(population):
    """Leave one subject out, refine from its refinement poses: on average over two held-out
    subjects the refined bone lengths are nearer the truth than the initial guess (measured
    1.74 -> 1.22 mm mean error), and within 3 mm for each (a refinement that forgets the
    signal model's intercept lands ~25 mm off)."""
    _, pop = population
    before, after = [], []
    for i in range(2):
        est = StretchEstimator().fit(pop[:i] + pop[i + 1:])
        session = pop[i].session
        x0 = est.initial_bones(session)
        poses = np.isin(np.asarray(session.labels), list(ss.REFINEMENT_POSES))
        traj, _ = refine.refine(x0, np.diag(est.prior_var_), session.values[poses],
                                est.likelihood_)
        before.append(np.abs(x0 - pop[i].bones_mm).mean())
        after.append(np.abs(traj[-1] - pop[i].bones_mm).mean())
    assert np.mean(after) < np.mean(before), (before, after)
    assert max(after) < 3.0, after


def test_kalman_recovers_a_known_linear_system():
    rng = np.random.default_rng(0)
    n, d = 3000, 2
    q = ss._smooth_noise(rng, n, 60.0, 0.3, d)
    Hs = rng.normal(0, 1, (3, d))
    y = q @ Hs.T + 0.05 * rng.standard_normal((n, 3))
    model = kalman.fit_kalman([q[:2000]], [y[:2000]], lags=3)
    est = kalman.KalmanFilter(model).run(y[2000:])
    raw = np.linalg.lstsq(Hs, y[2000:].T, rcond=None)[0].T
    assert np.abs(est - q[2000:]).mean() < np.abs(raw - q[2000:]).mean()
    assert np.abs(est - q[2000:]).mean() < 0.05


def test_kalman_model_round_trips(tmp_path):
    rng = np.random.default_rng(1)
    q = ss._smooth_noise(rng, 500, 60.0, 0.3, 2)
    model = kalman.fit_kalman([q], [q @ np.ones((2, 3)) + 0.01 * rng.standard_normal((500, 3))])
    model.save(tmp_path / "k.npz")
    back = kalman.KalmanModel.load(tmp_path / "k.npz")
    assert np.allclose(back.K, model.K) and back.lags == 6


def test_thumb_sweep_finds_the_true_offsets():
    rng = np.random.default_rng(4)
    s = ss.make_stretch_subject("x", rng)
    rel_meta, rel_prox = ss.mocap_thumb_rotations(s, rng, noise_deg=0.3, cycles=2)
    a, g = thumb.identify_offsets(rel_meta, rel_prox, coarse_deg=2.0, fine_deg=0.1)
    assert abs(np.rad2deg(a - s.alpha_abd)) < 1.0
    assert abs(np.rad2deg(g - s.gamma_roll)) < 2.0


def test_scalar_fingertip_model_matches_vectorised_fk():
    rng = np.random.default_rng(2)
    b = ss.BONE_RATIOS * 185.0
    q = rng.uniform(-0.3, 1.2, (20, 10))
    vec = fingertip_positions(b, 0.7, -1.2, q)
    m = FingertipModel(b, 0.7, -1.2)
    assert np.allclose(vec, np.array([m.tips(x) for x in q.tolist()]))
    straight = fingertip_positions(b, 0.0, 0.0, np.zeros((1, 10)))[0]
    assert straight[1, 0] == pytest.approx(b[9] + b[2] + b[1] + b[0])  # index along x


def test_bad_session_names_the_source(population):
    _, pop = population
    rec = pop[0].session
    unlabelled = type(rec)(rec.times, rec.values, rec.channels, rec.units, rec.layout,
                           rec.rate_hz, None, None, {}, "s.csv")
    with pytest.raises(RecordingError, match="s.csv"):
        bones.initial_signal(unlabelled)


def test_kapandji_check_on_personal_hands(population):
    from graspsim.estimate.kapandji import kapandji_distances

    subjects, pop = population
    est = StretchEstimator().fit(pop[1:])
    res = est.personalise(pop[0].session)
    d = kapandji_distances(res["refined_mm"], res["alpha_abd"], res["gamma_roll"],
                           targets=("index.dp", "index.mp", "middle.dp"), starts=(0.3,))
    assert d["index.dp"] < 2.0 and d["index.mp"] < 2.0 and d["middle.dp"] < 15.0


def test_same_population_same_personal_hand_and_filter(population):
    _, pop = population
    a = StretchEstimator().fit(pop[1:6])
    b = StretchEstimator().fit(pop[1:6])
    ra, rb = a.personalise(pop[0].session), b.personalise(pop[0].session)
    assert np.array_equal(ra["refined_mm"], rb["refined_mm"]) and ra["group"] == rb["group"]
    assert np.array_equal(a.kalman_["large"].K, b.kalman_["large"].K)
    again = synthetic_population(8, np.random.default_rng(11))[1]
    assert np.array_equal(again[3].session.values, pop[3].session.values)


def test_refinement_step_weight_comes_from_the_calibration_subjects(population):
    """personalise takes the weighted step of Eqs. 6-10, the weight fitted by leave-one-out on
    the calibration subjects (measured 0.59 here). With each subject's refinement signals
    swapped for another's, the steps point nowhere useful and the weight falls (measured 0.06)."""
    _, pop = population
    est = StretchEstimator().fit(pop[1:])
    assert 0.1 < est.refine_weight_ <= 1.0
    res = est.personalise(pop[0].session)
    samples = pop[0].session.values[np.isin(np.asarray(pop[0].session.labels),
                                            list(ss.REFINEMENT_POSES))]
    traj, _ = refine.refine(res["initial_mm"], np.diag(est.prior_var_), samples,
                            est.likelihood_)
    step = traj[-1] - res["initial_mm"]
    assert np.allclose(res["refined_mm"], res["initial_mm"] + est.refine_weight_ * step)
    Y = np.array([p.bones_mm for p in pop[1:]])
    X = np.array([bones.initial_signal(p.session) for p in pop[1:]])
    loo, _ = bones.leave_one_out(X, Y)
    signals = [pop[1 + (k + 3) % 7].session.values[np.isin(
        np.asarray(pop[1 + (k + 3) % 7].session.labels), list(ss.REFINEMENT_POSES))]
        for k in range(7)]
    swapped = est._fit_refine_weight(Y, signals, loo)
    assert 0.0 <= swapped < 0.5 * est.refine_weight_, (swapped, est.refine_weight_)
