"""Grasp-type recognition: features, segmentation, GMM and MLP classifiers, model store.

torch is needed only by the MLP (``graspsim.classify.mlp``), imported on first use.
"""

from graspsim.classify.choice import choose_preshape
from graspsim.classify.features import FeatureSpec
from graspsim.classify.gmm import GMMGraspClassifier
from graspsim.classify.online import OnlineGraspClassifier
from graspsim.classify.segmentation import GraspSegment, StreamSegmenter, find_segments
from graspsim.classify.store import StoredModel, load_model, save_model

__all__ = [
    "FeatureSpec", "GMMGraspClassifier", "GraspSegment", "OnlineGraspClassifier",
    "StoredModel", "StreamSegmenter", "choose_preshape", "find_segments", "load_model",
    "save_model", "MLPGraspClassifier",
]


def __getattr__(name: str):
    if name == "MLPGraspClassifier":
        from graspsim.classify.mlp import MLPGraspClassifier

        return MLPGraspClassifier
    raise AttributeError(name)
