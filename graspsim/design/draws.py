"""Seeded draws of generated household objects, and which objects two draws share."""

from __future__ import annotations

import numpy as np

#: Role -> (study sub-folder, object name prefix).
ROLES = {"training": ("training_objects", "train_"), "heldout": ("heldout_objects", "heldout_")}


def drawn_objects(settings: dict, role: str,
                  rng: np.random.Generator | None = None) -> list:
    """The household objects a ``{count, seed, kinds}`` draw makes (meshes, not yet files);
    ``rng`` (default: a new one from the seed) goes on to scan-style their files."""
    from graspsim.scene.household import household_set

    rng = np.random.default_rng(settings["seed"]) if rng is None else rng
    return household_set(rng, settings["count"], tuple(settings["kinds"]),
                         prefix=ROLES[role][1])


def _identity(obj) -> tuple:
    """What makes two drawn objects the same object: kind and every drawn dimension."""
    return obj.kind, tuple(sorted((k, round(v, 9)) for k, v in obj.dims.items()))


def shared_objects(training: dict | None, heldout: dict | None) -> list[tuple[str, str]]:
    """(training, held-out) name pairs of drawn objects that are one object in both draws."""
    if training is None or heldout is None:
        return []
    held = {_identity(o): o.name for o in drawn_objects(heldout, "heldout")}
    return [(o.name, held[_identity(o)]) for o in drawn_objects(training, "training")
            if _identity(o) in held]
