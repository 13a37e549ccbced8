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
