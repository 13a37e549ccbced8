"""Training and held-out draws of generated objects: disjoint in the shipped spec, refused
when they share an object, and part of what makes two studies the same."""

from __future__ import annotations

import pytest
from design_helpers import TINY, write_spec

from graspsim.design.draws import drawn_objects, shared_objects
from graspsim.design.spec import load_design
from graspsim.errors import SpecError

KINDS = "[pen_cap, small_sphere, card, key]"


def _drawn(training: str, heldout: str) -> str:
    return TINY.replace("  objects: [can_66]\n  grasp_types: [cylindrical]\n",
                        f"  household: {training}\n  grasp_types: suited\n") + (
        f"heldout:\n  household: {heldout}\n")


def test_the_shipped_bh3_study_trains_on_objects_it_never_holds_out():
    spec = load_design("bh3_links")
    assert spec.training_household is not None and spec.household is not None
    train = drawn_objects(spec.training_household, "training")
    held = drawn_objects(spec.household, "heldout")
    assert len(train) == spec.training_household["count"] and len(held) == 24
    assert shared_objects(spec.training_household, spec.household) == []
    assert not {o.name for o in train} & {o.name for o in held}
    dims = {(o.kind, tuple(sorted(o.dims.items()))) for o in held}
    assert all((o.kind, tuple(sorted(o.dims.items()))) not in dims for o in train)
    # the training draw holds every held-out kind (it can see the sphere-vs-plate trade-off)
    assert {o.kind for o in train} == {o.kind for o in held}


def test_the_same_draw_is_found_shared():
    draw = {"count": 4, "seed": 11, "kinds": ["card", "small_sphere"]}
    shared = shared_objects(draw, dict(draw, count=6))
    assert [a for a, _ in shared] == [o.name for o in drawn_objects(draw, "training")]
    assert all(a.startswith("train_") and b.startswith("heldout_") for a, b in shared)
    assert shared_objects(draw, dict(draw, seed=12)) == []


def test_a_training_draw_sharing_heldout_objects_is_refused(tmp_path):
    text = _drawn(f"{{count: 2, seed: 5, kinds: {KINDS}}}",
                  f"{{count: 3, seed: 5, kinds: {KINDS}}}")
    with pytest.raises(SpecError) as err:
        load_design(write_spec(tmp_path, text, "same.yaml"))
    assert err.value.field == "objective.household" and "2 of its objects" in str(err.value)
    ok = load_design(write_spec(tmp_path, text.replace("count: 3, seed: 5", "count: 3, seed: 6"),
                                "other.yaml"))
    assert ok.objects == () and ok.training_household["seed"] == 5


def test_named_training_objects_may_not_be_held_out(tmp_path):
    text = TINY + "heldout:\n  objects: [box_70, can_66]\n"
    with pytest.raises(SpecError) as err:
        load_design(write_spec(tmp_path, text, "named.yaml"))
    assert err.value.field == "heldout.objects" and "can_66" in str(err.value)


def test_the_training_draw_is_part_of_the_study_hash(tmp_path):
    a = _drawn(f"{{count: 2, seed: 5, kinds: {KINDS}}}", f"{{count: 3, seed: 6, kinds: {KINDS}}}")
    specs = [load_design(write_spec(tmp_path, t, f"{k}.yaml")) for k, t in enumerate(
        [a, a.replace("count: 2, seed: 5", "count: 2, seed: 7"),
         a.replace("count: 2, seed: 5", "count: 4, seed: 5")])]
    assert len({s.hash for s in specs}) == 3
    assert len({s.heldout_key() for s in specs}) == 1
    # a spec without a draw keeps the hash it had before draws existed (its studies resume)
    assert "training_household" not in load_design(write_spec(tmp_path, TINY)).to_dict()
