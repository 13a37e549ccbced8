"""A study's generated object sets: written once into their own folders, training apart from
held-out (other names, other meshes), reused when asked again."""

from __future__ import annotations

import hashlib
from pathlib import Path

from design_helpers import TINY, write_spec

from graspsim.design.objectsets import heldout_objects, training_objects
from graspsim.design.spec import load_design
from graspsim.scene import load_object


def _meshes(folder: str) -> set[str]:
    return {hashlib.sha256(p.read_bytes()).hexdigest()
            for p in Path(folder).rglob("*.obj")}


def test_training_and_heldout_sets_are_written_apart(tmp_path):
    text = TINY.replace("  grasp_types: [cylindrical]\n",
                        "  household: {count: 1, seed: 5, kinds: [card]}\n"
                        "  grasp_types: suited\n")
    text += "heldout:\n  household: {count: 1, seed: 6, kinds: [card]}\n"
    spec = load_design(write_spec(tmp_path, text))
    root = tmp_path / "study"
    train = training_objects(spec, root)
    held = heldout_objects(spec, root)
    assert train[0] == "can_66" and len(train) == 2 and len(held) == 1
    drawn = Path(train[1])
    assert drawn.parent.parent.name == "training_objects" and drawn.name.startswith("train_")
    assert Path(held[0]).parent.parent.name == "heldout_objects"
    assert Path(held[0]).name.startswith("heldout_")
    assert load_object(train[1]).name != load_object(held[0]).name
    assert _meshes(train[1]) and not _meshes(train[1]) & _meshes(held[0])
    stamp = (drawn / "object.yaml").stat().st_mtime_ns
    assert training_objects(spec, root) == train  # reused, not written again
    assert (drawn / "object.yaml").stat().st_mtime_ns == stamp
