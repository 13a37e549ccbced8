"""Grasp-type recognition: features, segmentation, GMM and MLP classifiers, model store.

Names are imported on first use, so ``graspsim --help`` stays fast and torch is needed
only by the MLP (``graspsim.classify.mlp``).
"""

from __future__ import annotations

import importlib

_WHERE = {
    "FeatureSpec": "features",
    "GMMGraspClassifier": "gmm",
    "MLPGraspClassifier": "mlp",
    "GraspSegment": "segmentation",
    "StreamSegmenter": "segmentation",
    "find_segments": "segmentation",
    "OnlineGraspClassifier": "online",
    "StoredModel": "store",
    "load_model": "store",
    "save_model": "store",
    "choose_preshape": "choice",
    "load_dataset": "dataset",
    "evaluate": "evaluate",
}

__all__ = sorted(_WHERE)


def __getattr__(name: str):
    if name in _WHERE:
        return getattr(importlib.import_module(f"graspsim.classify.{_WHERE[name]}"), name)
    raise AttributeError(f"module 'graspsim.classify' has no attribute {name!r}")
