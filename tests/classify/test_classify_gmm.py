import numpy as np
import pytest
from conftest import gaussian_blobs
from sklearn.utils.estimator_checks import parametrize_with_checks

from graspsim.classify.gmm import GMMGraspClassifier


# No check is skipped: the default estimator passes every scikit-learn estimator check.
@parametrize_with_checks([GMMGraspClassifier(max_iter=50)])
def test_sklearn_estimator_checks(estimator, check):
    check(estimator)


def test_numpy_scoring_path_matches_predict_proba():
    rng = np.random.default_rng(0)
    X, y = gaussian_blobs(rng)
    for cov in ("full", "diag", "tied", "spherical"):
        clf = GMMGraspClassifier(covariance_type=cov, random_state=1).fit(X, y)
        P = clf.predict_proba(X[:20])
        fast = np.array([clf.score_one(x) for x in X[:20]])
        np.testing.assert_allclose(fast, P, rtol=1e-7, atol=1e-10)


def test_same_seed_gives_identical_parameters():
    X, y = gaussian_blobs(np.random.default_rng(3))
    a = GMMGraspClassifier(random_state=5).fit(X, y)
    b = GMMGraspClassifier(random_state=5).fit(X, y)
    for ga, gb in zip(a.mixtures_, b.mixtures_, strict=True):
        np.testing.assert_array_equal(ga.means_, gb.means_)
        np.testing.assert_array_equal(ga.covariances_, gb.covariances_)
        np.testing.assert_array_equal(ga.weights_, gb.weights_)


def test_defaults_are_sane_at_twenty_samples_per_class():
    """facts.md section 9: 5 full components on 20 samples degenerate; the defaults must not."""
    acc_good, acc_bad = [], []
    for seed in (11, 12, 13):
        X, y = gaussian_blobs(np.random.default_rng(seed), n_per_class=30, sep=1.2)
        train = np.concatenate([np.arange(k * 30, k * 30 + 20) for k in range(5)])
        test = np.setdiff1d(np.arange(len(y)), train)
        good = GMMGraspClassifier(random_state=0).fit(X[train], y[train])
        bad = GMMGraspClassifier(covariance_type="full", reg_covar=1e-6, random_state=0)
        bad.fit(X[train], y[train])
        acc_good.append(np.mean(good.predict(X[test]) == y[test]))
        acc_bad.append(np.mean(bad.predict(X[test]) == y[test]))
    assert np.mean(acc_good) > 0.85
    assert np.mean(acc_good) > np.mean(acc_bad) + 0.15
    assert np.all(np.isfinite(good.class_log_likelihood(X[test])))
    assert good.class_log_likelihood(X[test]).max(axis=1).mean() > -60


def test_bic_picks_components_per_class():
    rng = np.random.default_rng(2)
    one = rng.normal(0, 1, size=(60, 2))
    two = np.concatenate([rng.normal(-6, 0.5, size=(40, 2)), rng.normal(6, 0.5, size=(40, 2))])
    X = np.concatenate([one, two + [0, 20]])
    y = np.array(["one"] * 60 + ["two"] * 80)
    clf = GMMGraspClassifier(n_components="bic", covariance_type="full", reg_covar=1e-3,
                             random_state=0).fit(X, y)
    assert list(clf.n_components_) == [1, 2]


def test_bad_parameters_are_refused():
    X, y = gaussian_blobs(np.random.default_rng(0), n_per_class=10)
    for bad in ({"covariance_type": "weird"}, {"n_components": "aic"}, {"n_components": 0},
                {"reg_covar": -1.0}):
        with pytest.raises(ValueError):
            GMMGraspClassifier(**bad).fit(X, y)


def _imbalanced(rng, n_major=300, n_minor=30, shift=1.0, d=3):
    """Two overlapping classes, ten times more of one: priors decide the overlap region."""
    X = np.concatenate([rng.normal(0.0, 1.0, size=(n_major, d)),
                        rng.normal(shift, 1.0, size=(n_minor, d))])
    y = np.array(["major"] * n_major + ["minor"] * n_minor)
    return X, y


def test_empirical_priors_follow_class_counts_in_every_scoring_path():
    X, y = _imbalanced(np.random.default_rng(4))
    clf = GMMGraspClassifier(n_components=1, covariance_type="full", random_state=0).fit(X, y)
    np.testing.assert_allclose(np.exp(clf.class_log_prior_), [300 / 330, 30 / 330])
    ll = clf.class_log_likelihood(X[:25])
    joint = ll + np.log([300 / 330, 30 / 330])
    expected = np.exp(joint - joint.max(axis=1, keepdims=True))
    expected /= expected.sum(axis=1, keepdims=True)
    np.testing.assert_allclose(clf.predict_proba(X[:25]), expected, rtol=1e-6)
    np.testing.assert_allclose([clf.score_one(x) for x in X[:25]], expected, rtol=1e-6)
    # half way between the class means, likelihoods are about equal: the prior wins
    mid = np.full((1, 3), 0.5)
    assert clf.predict(mid)[0] == "major" and clf.predict_proba(mid)[0, 0] > 0.8
    assert clf.score_one(mid[0])[0] > 0.8


def test_priors_pay_off_on_imbalanced_data_and_uniform_ignores_them():
    rng = np.random.default_rng(5)
    X, y = _imbalanced(rng)
    Xt, yt = _imbalanced(rng)
    emp = GMMGraspClassifier(n_components=1, random_state=0).fit(X, y)
    uni = GMMGraspClassifier(n_components=1, priors="uniform", random_state=0).fit(X, y)
    np.testing.assert_allclose(np.exp(uni.class_log_prior_), [0.5, 0.5])
    acc_emp = np.mean(emp.predict(Xt) == yt)
    acc_uni = np.mean(uni.predict(Xt) == yt)
    assert acc_emp > acc_uni + 0.1  # uniform priors call many majority samples "minor"
    assert np.mean(uni.predict(Xt) == "minor") > 2 * np.mean(emp.predict(Xt) == "minor")
    # identical likelihoods, different priors: the posteriors differ only by the prior ratio
    log_ratio = (np.log(emp.predict_proba(Xt[:5])[:, 0] / emp.predict_proba(Xt[:5])[:, 1])
                 - np.log(uni.predict_proba(Xt[:5])[:, 0] / uni.predict_proba(Xt[:5])[:, 1]))
    np.testing.assert_allclose(log_ratio, np.log(10.0), rtol=1e-6)
