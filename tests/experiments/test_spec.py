"""Experiment specs: the shipped one, and errors that name the file and the field."""

from pathlib import Path

import pytest

from graspsim.errors import SpecError
from graspsim.experiments.spec import expand, load_experiment, trial_config
from graspsim.scene import list_objects, load_object

ROOT = Path(__file__).resolve().parents[2]


def test_shipped_hands_experiment_expands_to_every_suited_pair():
    spec = load_experiment(ROOT / "experiments" / "hands.yaml")
    keys = expand(spec)
    pairs = sum(len(load_object(n).grasp_types) for n in list_objects())
    assert list(spec.hands) == ["bh3", "sah", "human"]
    assert len(keys) == 3 * pairs * 10
    assert len({k.id for k in keys}) == len(keys)
    for k in keys:
        assert k.grasp_type in load_object(k.object).grasp_types


def test_sweep_is_a_product_and_reaches_the_trial_config(spec_file):
    spec = load_experiment(spec_file(sweep={"accel": [4.9, 9.81], "friction_scale": [0.5, 1]},
                                     trial={"hold_time": 0.25}))
    keys = expand(spec)
    assert len(keys) == 2 * 2 * 2
    assert {k.params for k in keys} == {
        (("accel", a), ("friction_scale", f)) for a in (4.9, 9.81) for f in (0.5, 1.0)}
    cfg = spec.trial_config(keys[0])
    assert cfg.accel == 4.9 and cfg.hold_time == 0.25
    assert trial_config({}, (("check_every", 4.0),)).check_every == 4


def test_hash_follows_content_not_formatting(spec_file, tmp_path):
    a = load_experiment(spec_file(seeds=3))
    b_path = tmp_path / "b.yaml"
    b_path.write_text("# same experiment, other layout\nname: tiny\nhands: bh3\n"
                      "objects: [can_66]\ngrasp_types: cylindrical\nseeds: [0, 1, 2]\n")
    assert load_experiment(b_path).hash == a.hash
    assert load_experiment(spec_file(seeds=4)).hash != a.hash


def test_objects_by_type(spec_file):
    spec = load_experiment(spec_file(objects={"by_type": ["chuck"]}, grasp_types="suited"))
    assert set(spec.objects) == {"pen_cap", "sphere_25"}


@pytest.mark.parametrize("fields, where, words", [
    ({"hands": ["bh3", "nohand"]}, "hands[1]", "unknown hand 'nohand'"),
    ({"hands": []}, "hands", "non-empty list"),
    ({"objects": ["can_66", "nothing"]}, "objects[1]", "unknown object 'nothing'"),
    ({"objects": {"by_type": ["hug"]}}, "objects.by_type[0]", "unknown grasp type 'hug'"),
    ({"grasp_types": ["cylindrical", "grab"]}, "grasp_types[1]", "unknown grasp type 'grab'"),
    ({"seeds": 0}, "seeds", "count 1..100000"),
    ({"seeds": 1000000000}, "seeds", "count 1..100000"),
    ({"seeds": [0, "one"]}, "seeds[1]", "integer >= 0"),
    ({"seeds": [1, 1]}, "seeds", "repeat"),
    ({"sweep": {"gravity": [1, 2]}}, "sweep.gravity", "unknown parameter"),
    ({"sweep": {"accel": [4.9, "x"]}}, "sweep.accel[1]", "expected a number"),
    ({"sweep": {"accel": []}}, "sweep.accel", "non-empty list"),
    ({"trial": {"friction_scale": 0.5}}, "trial.friction_scale", "unknown parameter"),
    ({"trial": {"accel": 1.0}, "sweep": {"accel": [2.0]}}, "trial.accel", "one place"),
    ({"plan": "fancy"}, "plan", "unknown plan source"),
    ({"colour": "red"}, "colour", "unknown field"),
])
def test_bad_specs_name_file_and_field(spec_file, fields, where, words):
    path = spec_file(**fields)
    with pytest.raises(SpecError) as err:
        load_experiment(path)
    assert err.value.field == where
    assert str(path) in str(err.value) and words in str(err.value)


def test_missing_fields_and_bad_yaml(tmp_path):
    path = tmp_path / "e.yaml"
    path.write_text("hands: [bh3]\n")
    with pytest.raises(SpecError, match="seeds: missing"):
        load_experiment(path)
    path.write_text("hands: [bh3\nseeds: 2\n")
    with pytest.raises(SpecError, match="line 2"):
        load_experiment(path)


def test_shipped_experiment_by_name():
    assert load_experiment("hands").source == (ROOT / "experiments" / "hands.yaml").resolve()
    with pytest.raises(SpecError, match="cannot read experiment"):
        load_experiment("no_such_experiment")
