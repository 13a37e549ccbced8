"""The classifier manifest is covered by its hash; a model giving NaN probabilities is refused."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest

from graspsim.classify.features import FeatureSpec
from graspsim.classify.gmm import GMMGraspClassifier
from graspsim.classify.store import PARAMS, load_model, model_digest, save_model
from graspsim.errors import GraspSimError


@pytest.fixture()
def stored(tmp_path):
    rng = np.random.default_rng(3)
    X = np.vstack([rng.normal(m, 0.1, size=(20, 2)) for m in (0.0, 1.0, 2.0)])
    y = np.repeat(["a", "b", "c"], 20)
    clf = GMMGraspClassifier(n_components=1, random_state=0).fit(X, y)
    spec = FeatureSpec(channels=("thumb.mcp", "index.mcp"))
    return save_model(tmp_path / "m", clf, spec, {"n_samples": 60}, layout="custom")


def _edit(folder, change) -> None:
    path = folder / "manifest.json"
    m = json.loads(path.read_text())
    change(m)
    path.write_text(json.dumps(m, indent=2, sort_keys=True))


def test_a_saved_model_loads(stored):
    assert load_model(stored).classes == ("a", "b", "c")


@pytest.mark.parametrize("change", [
    lambda m: m.__setitem__("classes", ["a", "b", "e"]),
    lambda m: m["feature_spec"].__setitem__("reference", "absolute"),
    lambda m: m["feature_spec"].__setitem__("channels", ["index.mcp", "thumb.mcp"]),
    lambda m: m.pop("model_sha256"),
])
def test_an_edited_manifest_is_refused(stored, change):
    _edit(stored, change)
    with pytest.raises(GraspSimError, match="model_sha256"):
        load_model(stored)


def test_nan_probabilities_refused_at_load(stored):
    params = stored / PARAMS
    with np.load(params) as npz:
        arrays = {k: npz[k] for k in npz.files}
    arrays["scaler_scale"] = np.full_like(arrays["scaler_scale"], 1e-300)
    np.savez(params, **arrays)
    digest = hashlib.sha256(params.read_bytes()).hexdigest()

    def rehash(m):  # a consistent manifest: only the numbers are bad
        m["files"][PARAMS]["sha256"] = digest
        m["model_sha256"] = model_digest(m)

    _edit(stored, rehash)
    with pytest.raises(GraspSimError, match="NaN probabilities"):
        load_model(stored)
