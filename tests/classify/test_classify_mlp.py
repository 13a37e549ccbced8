import subprocess
import sys

import numpy as np
import pytest
from conftest import gaussian_blobs

torch = pytest.importorskip("torch")

from graspsim.classify.mlp import MLPGraspClassifier  # noqa: E402


def test_import_classify_does_not_import_torch():
    code = ("import sys, graspsim.classify as c; c.load_model('default'); c.GMMGraspClassifier; "
            "c.OnlineGraspClassifier; assert 'torch' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_same_seed_gives_identical_weights_and_other_seed_differs():
    X, y = gaussian_blobs(np.random.default_rng(0), n_per_class=20)
    a = MLPGraspClassifier(random_state=3, max_epochs=25).fit(X, y)
    b = MLPGraspClassifier(random_state=3, max_epochs=25).fit(X, y)
    c = MLPGraspClassifier(random_state=4, max_epochs=25).fit(X, y)
    sa, sb, sc = (m.network_.state_dict() for m in (a, b, c))
    for k in sa:
        assert torch.equal(sa[k], sb[k])
    assert any(not torch.equal(sa[k], sc[k]) for k in sa)


def test_learns_held_out_blobs_and_stops_early():
    rng = np.random.default_rng(1)
    X, y = gaussian_blobs(rng, n_per_class=60, sep=1.0)
    perm = rng.permutation(len(y))
    train, test = perm[:200], perm[200:]
    clf = MLPGraspClassifier(random_state=0, max_epochs=2000, patience=30).fit(X[train], y[train])
    assert np.mean(clf.predict(X[test]) == y[test]) > 0.8
    assert clf.n_iter_ < 2000  # early stopping on the validation split kicked in
    P = clf.predict_proba(X[test])
    np.testing.assert_allclose(P.sum(axis=1), 1.0)
    np.testing.assert_allclose(clf.score_one(X[test[0]]), P[0])


def test_torch_global_rng_is_left_alone():
    X, y = gaussian_blobs(np.random.default_rng(0), n_per_class=10)
    torch.manual_seed(123)
    expected = torch.rand(3)
    torch.manual_seed(123)
    MLPGraspClassifier(random_state=0, max_epochs=5).fit(X, y)
    assert torch.equal(torch.rand(3), expected)


def _mlp_checks():
    from sklearn.utils.estimator_checks import parametrize_with_checks

    # No check is skipped for the MLP either.
    return parametrize_with_checks([MLPGraspClassifier(max_epochs=20, patience=5)])


@_mlp_checks()
def test_sklearn_estimator_checks_mlp(estimator, check):
    check(estimator)


def test_class_noise_factors_reproduce_each_class_covariance():
    from graspsim.classify.mlp import class_factors

    rng = np.random.default_rng(5)
    Z = np.concatenate([rng.normal([0, 0, 0], [1.0, 0.1, 0.5], (400, 3)),
                        rng.normal([5, 5, 5], [0.2, 2.0, 0.3], (400, 3))])
    y = np.repeat([0, 1], 400)
    R = class_factors(Z, y, 0.1)
    for k in (0, 1):
        zk = Z[y == k]
        np.testing.assert_allclose(R[k].T @ R[k], np.cov(zk.T) + 0.1 * np.eye(3), atol=1e-9)


def test_class_shaped_noise_ignores_a_class_own_spread_direction():
    """Held-out samples shifted along each class's own spread (a new subject) stay right."""
    rng = np.random.default_rng(6)
    n = 80
    # class a spreads along x, class b along y; the test points sit far out along those axes
    a = np.column_stack([rng.normal(0, 1.0, n), rng.normal(0, 0.05, n)])
    b = np.column_stack([rng.normal(1.0, 0.05, n), rng.normal(1.0, 1.0, n)])
    X, y = np.vstack([a, b]), np.repeat(["a", "b"], n)
    test = np.array([[2.6, 0.0], [-2.6, 0.0], [1.0, 3.5], [1.0, -1.6]])
    clf = MLPGraspClassifier(random_state=0, noise_shape="class").fit(X, y)
    assert list(clf.predict(test)) == ["a", "a", "b", "b"]
    p = clf.predict_proba(test)
    # confident out there (isotropic noise at this seed: 0.93 and 0.88 for the 1st and 4th)
    assert min(p[0, 0], p[1, 0], p[2, 1], p[3, 1]) >= 0.97, p
    with pytest.raises(ValueError, match="noise_shape"):
        MLPGraspClassifier(noise_shape="pink").fit(X, y)
