import json
import shutil

import numpy as np
import pytest

from graspsim.classify.features import FeatureSpec
from graspsim.classify.gmm import GMMGraspClassifier
from graspsim.classify.store import load_model, save_model
from graspsim.errors import ModelStoreError


@pytest.fixture(scope="module")
def gmm_dir(tmp_path_factory, synth_data):
    d = tmp_path_factory.mktemp("store") / "m"
    clf = GMMGraspClassifier(covariance_type="full", reg_covar=0.1, random_state=0)
    clf.fit(synth_data.X, synth_data.y)
    save_model(d, clf, FeatureSpec(), synth_data.summary(), {"note": 1}, layout="cyberglove22")
    return d, clf


def test_gmm_round_trip_predicts_identically(gmm_dir, synth_data):
    d, clf = gmm_dir
    stored = load_model(d)
    assert stored.manifest["training_data"]["sha256"] == synth_data.sha256()
    assert stored.spec == FeatureSpec()
    np.testing.assert_allclose(stored.classifier.predict_proba(synth_data.X),
                               clf.predict_proba(synth_data.X), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(stored.classifier.score_one(synth_data.X[0]),
                               clf.predict_proba(synth_data.X[:1])[0], rtol=1e-8)


def test_saving_is_byte_reproducible(gmm_dir, tmp_path, synth_data):
    d, clf = gmm_dir
    save_model(tmp_path / "m", clf, FeatureSpec(), synth_data.summary(), {"note": 1},
               layout="cyberglove22")
    assert (tmp_path / "m" / "params.npz").read_bytes() == (d / "params.npz").read_bytes()


def _tamper(src, tmp_path, edit):
    d = tmp_path / "bad"
    shutil.copytree(src, d)
    m = json.loads((d / "manifest.json").read_text())
    edit(m, d)
    if m is not None:
        (d / "manifest.json").write_text(json.dumps(m))
    return d


def _set(path, value):
    def edit(m, d):
        node = m
        for k in path[:-1]:
            node = node[k]
        if value is KeyError:
            del node[path[-1]]
        else:
            node[path[-1]] = value
    return edit


@pytest.mark.parametrize("edit, words", [
    (_set(["format"], "something-else"), "format"),
    (_set(["format_version"], 99), "format_version"),
    (_set(["classes"], ["a"]), "classes"),
    (_set(["classes"], ["chuck", "chuck", "hook"]), "classes"),
    (_set(["model_type"], "svm"), "model_type"),
    (_set(["n_features"], 14), "n_features"),
    (_set(["feature_spec", "reduce"], "median"), "reduce"),
    (_set(["feature_spec", "bogus"], 1), "bogus"),
    (_set(["hyperparameters", "covariance_type"], "weird"), "hyperparameters"),
    (_set(["training_data"], KeyError), "training_data"),
    (_set(["files", "params.npz", "sha256"], "0" * 64), "SHA-256"),
    (_set(["files", "params.npz", "arrays", "scaler_mean", "shape"], [3]), "scaler_mean"),
])
def test_tampered_manifest_is_refused(gmm_dir, tmp_path, edit, words):
    d = _tamper(gmm_dir[0], tmp_path, edit)
    with pytest.raises(ModelStoreError, match=words):
        load_model(d)


def test_changed_params_file_and_broken_json_are_refused(gmm_dir, tmp_path):
    d = _tamper(gmm_dir[0], tmp_path, lambda m, d: None)
    blob = bytearray((d / "params.npz").read_bytes())
    blob[-30] ^= 0xFF
    (d / "params.npz").write_bytes(bytes(blob))
    with pytest.raises(ModelStoreError, match="SHA-256"):
        load_model(d)
    (d / "manifest.json").write_text("{not json")
    with pytest.raises(ModelStoreError, match="line 1"):
        load_model(d)


def test_pickled_arrays_are_never_loaded(gmm_dir, tmp_path):
    """An object array smuggled into params.npz (with a matching hash) is refused unopened."""
    import hashlib

    d = _tamper(gmm_dir[0], tmp_path, lambda m, d: None)
    arrays = dict(np.load(d / "params.npz"))
    arrays["scaler_mean"] = np.array([{"evil": 1}] * 15, dtype=object)
    np.savez(d / "params.npz", **arrays)
    m = json.loads((d / "manifest.json").read_text())
    m["files"]["params.npz"]["sha256"] = hashlib.sha256((d / "params.npz").read_bytes()).hexdigest()
    m["files"]["params.npz"]["arrays"]["scaler_mean"]["dtype"] = "object"
    (d / "manifest.json").write_text(json.dumps(m))
    with pytest.raises(ModelStoreError, match="pickle|numeric"):
        load_model(d)


def test_mlp_round_trip_and_weights_only(tmp_path, synth_data):
    torch = pytest.importorskip("torch")
    from graspsim.classify.mlp import MLPGraspClassifier

    clf = MLPGraspClassifier(random_state=0, max_epochs=100).fit(synth_data.X, synth_data.y)
    d = save_model(tmp_path / "mlp", clf, FeatureSpec(), synth_data.summary())
    stored = load_model(d)
    np.testing.assert_allclose(stored.classifier.predict_proba(synth_data.X),
                               clf.predict_proba(synth_data.X), rtol=1e-10)
    # a pickled non-tensor object in mlp.pt is refused even with a matching hash
    import hashlib

    torch.save({"net": [1, 2, 3], "fn": print}, d / "mlp.pt")
    m = json.loads((d / "manifest.json").read_text())
    m["files"]["mlp.pt"]["sha256"] = hashlib.sha256((d / "mlp.pt").read_bytes()).hexdigest()
    (d / "manifest.json").write_text(json.dumps(m))
    with pytest.raises(ModelStoreError, match="state_dict"):
        load_model(d)


def _rewrite_params(d, change):
    """Rewrite params.npz through ``change(arrays)`` and re-sign it in the manifest."""
    import hashlib

    arrays = dict(np.load(d / "params.npz"))
    change(arrays)
    np.savez(d / "params.npz", **arrays)
    m = json.loads((d / "manifest.json").read_text())
    m["files"]["params.npz"]["sha256"] = hashlib.sha256((d / "params.npz").read_bytes()).hexdigest()
    (d / "manifest.json").write_text(json.dumps(m))


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_one_non_finite_parameter_is_refused_even_when_signed(gmm_dir, tmp_path, bad):
    d = _tamper(gmm_dir[0], tmp_path, lambda m, d: None)

    def poison(arrays):
        arrays["scaler_mean"] = arrays["scaler_mean"].copy()
        arrays["scaler_mean"][3] = bad

    _rewrite_params(d, poison)
    with pytest.raises(ModelStoreError, match="scaler_mean.*NaN or infinity"):
        load_model(d)
