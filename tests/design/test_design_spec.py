"""Design specs: a valid one parses; each mistake names the file and the key."""

from __future__ import annotations

import pytest
from design_helpers import TINY, write_spec

from graspsim.design.paths import PathError, get_number, parse_path, set_number
from graspsim.design.spec import load_design
from graspsim.errors import SpecError


def test_tiny_spec_parses(tiny_spec):
    spec = load_design(tiny_spec)
    assert spec.name == "tiny" and spec.base == "bh3"
    assert [p.name for p in spec.parameters] == ["spread", "thumb_pitch"]
    assert spec.parameter("spread").scale and not spec.parameter("thumb_pitch").scale
    assert spec.objects == ("can_66",) and spec.grasp_types == ("cylindrical",)
    assert (spec.sampler, spec.seed, spec.designs) == ("tpe", 3, 3)


def test_the_hash_ignores_the_budget_only(tmp_path):
    a = load_design(write_spec(tmp_path, TINY, "a.yaml"))
    b = load_design(write_spec(tmp_path, TINY.replace("designs: 3", "designs: 9"), "b.yaml"))
    c = load_design(write_spec(tmp_path, TINY.replace("seed: 3", "seed: 4"), "c.yaml"))
    assert a.hash == b.hash != c.hash


@pytest.mark.parametrize("old, new, key, words", [
    ("base: bh3", "base: nohand", "base", "unknown hand"),
    ("base: bh3\n", "", "base", "missing"),
    ("range: [0.8, 1.2]", "range: [1.2, 0.8]", "parameters.spread.range", "low < high"),
    ("range: [-70, -50]", "range: [-70]", "parameters.thumb_pitch.range", "[low, high]"),
    ("origin.rpy[1]", "origin.rpy[5]", "parameters.thumb_pitch.path", "no [5]"),
    ("fingers[thumb].joints", "fingers[pinky].joints", "parameters.thumb_pitch.path",
     "no item named 'pinky'"),
    ("origin.rpy[1]", "origin", "parameters.thumb_pitch.path", "not a number"),
    ("- fingers[middle].joints[middle.lateral].origin.xyz[1]",
     "- fingers[middle].joints[middle.lateral].origin.xyz[1]\n      - fingers..x",
     "parameters.spread.paths[2]", "cannot read"),
    ("sampler: tpe", "sampler: annealing", "optimiser.sampler", "unknown sampler"),
    ("seeds: 1", "seeds: 0", "objective.seeds", "integer"),
    ("objects: [can_66]", "objects: [no_such_thing]", "objective.objects[0]", "unknown"),
    ("grasp_types: [cylindrical]", "grasp_types: [squeeze]", "objective.grasp_types[0]",
     "unknown grasp type"),
    ("name: tiny", "name: tiny\nwobble: 1", "wobble", "unknown field"),
    ("search: {budget: 24,", "search: {budjet: 24,", "objective.search.budjet",
     "unknown field"),
])
def test_mistakes_name_the_file_and_key(tmp_path, old, new, key, words):
    assert old in TINY
    path = write_spec(tmp_path, TINY.replace(old, new, 1), "bad.yaml")
    with pytest.raises(SpecError) as err:
        load_design(path)
    assert str(path) in str(err.value)
    assert err.value.field == key
    assert words in str(err.value)


def test_a_synergies_parameter_takes_no_path(tmp_path):
    text = TINY.replace("objective:", "  motors: {synergies: true, range: [2, 3], "
                                      "path: palm.mass}\nobjective:")
    with pytest.raises(SpecError, match="parameters.motors: a synergies parameter"):
        load_design(write_spec(tmp_path, text, "bad.yaml"))


def test_a_constraint_pose_must_exist(tmp_path):
    text = TINY + "constraints: {pose: splayed}\n"
    with pytest.raises(SpecError, match="constraints.pose: the base hand has no pose"):
        load_design(write_spec(tmp_path, text, "bad.yaml"))


def test_paths_read_and_write_numbers():
    data = {"fingers": [{"name": "a", "joints": [{"name": "a.b", "origin": {"xyz": [1, 2, 3]}}]}]}
    path = "fingers[a].joints[a.b].origin.xyz[2]"
    assert [s.text() for s in parse_path(path)] == ["fingers", "[a]", "joints", "[a.b]",
                                                   "origin", "xyz", "[2]"]
    assert get_number(data, path) == 3.0
    set_number(data, path, 7.5)
    assert data["fingers"][0]["joints"][0]["origin"]["xyz"] == [1, 2, 7.5]
    for bad in ("fingers.[0]", "[0].x", "fingers[a]joints", "fingers[a].nope"):
        with pytest.raises(PathError):
            get_number(data, bad)


def test_every_shipped_design_spec_loads():
    from graspsim.assets import data_dir
    from graspsim.design.build import base_values

    specs = sorted(data_dir("designs").glob("*.yaml"))
    assert len(specs) >= 2
    for path in specs:
        spec = load_design(path)
        values = base_values(spec)
        for p in spec.parameters:  # the base lies inside every range: the search can keep it
            if values[p.name] is not None:
                assert p.low <= values[p.name] <= p.high, (path.name, p.name)
