"""Recognition accuracy recomputed in the run: leave-one-subject-out over every shipped subject,
with the shipped models' own feature specs and hyperparameters (never read from a manifest)."""

import pytest

from graspsim.assets import data_dir
from graspsim.classify.dataset import load_dataset
from graspsim.classify.evaluate import evaluate, loso_splits
from graspsim.classify.features import FeatureSpec
from graspsim.classify.gmm import GMMGraspClassifier
from graspsim.classify.store import load_model

RECORDINGS = data_dir("recordings") / "synthetic"


def _loso(name, make, shipped_data):
    stored = load_model(name)
    default = stored.spec == FeatureSpec()
    data = shipped_data if default else load_dataset([RECORDINGS], stored.spec)
    splits = list(loso_splits(data.groups))
    assert len(splits) == 8  # every shipped subject is held out once
    params = dict(stored.manifest["hyperparameters"])
    return evaluate(lambda i: make(**params), data.X, data.y, splits, "loso")


def test_gmm_leave_one_subject_out_accuracy(shipped_data):
    result = _loso("default", GMMGraspClassifier, shipped_data)
    assert result.accuracy >= 0.95, result.table()
    assert min(result.split_accuracies) >= 0.85  # no subject is left behind


def test_mlp_leave_one_subject_out_accuracy(shipped_data):
    """The MLP scored only on subjects it was not trained on."""
    pytest.importorskip("torch")
    from graspsim.classify.mlp import MLPGraspClassifier

    result = _loso("default-mlp", MLPGraspClassifier, shipped_data)
    # class-shaped input noise: 97.25 % with the stored seed 0 in every fold, 98.0 % (the GMM's
    # figure) with seed i in fold i as bench/classify.py runs it; isotropic noise gave 95.75 %
    assert result.accuracy >= 0.97, result.table()
    assert min(result.split_accuracies) >= 0.85
