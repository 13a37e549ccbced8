"""Growing an experiment: more seeds, objects, hands or sweep values run only the new keys."""

import pyarrow.parquet as pq
import pytest
from experiment_helpers import stable
from store_helpers import parts

from graspsim.experiments.inputs import experiment_hash
from graspsim.experiments.runner import run_experiment
from graspsim.experiments.spec import expand, load_experiment
from graspsim.experiments.store import read_manifest, read_results

GROWTH = {
    "seeds": ({"seeds": 1}, {"seeds": 2}),
    "objects": ({"seeds": 1}, {"seeds": 1, "objects": ["can_66", "bottle_60"]}),
    "hands": ({"seeds": 1}, {"seeds": 1, "hands": ["bh3", "sah"]}),
    "sweep values": ({"seeds": 1, "sweep": {"accel": [9.81]}},
                     {"seeds": 1, "sweep": {"accel": [9.81, 4.9]}}),
}


@pytest.mark.parametrize("what", GROWTH)
def test_a_grown_spec_reuses_every_stored_trial_and_runs_only_new_keys(spec_file, tmp_path,
                                                                       what):
    small, big = GROWTH[what]
    out = tmp_path / "r"
    first = run_experiment(load_experiment(spec_file(**small)), out, quiet=True)
    kept = {p.name: pq.read_table(p) for p in parts(out)}
    grown = load_experiment(spec_file(**big))
    summary = run_experiment(grown, out, quiet=True)  # no --force
    assert summary.skipped == first.ran and summary.ran == len(expand(grown)) - first.ran > 0
    for name, table in kept.items():  # stored trials untouched
        assert pq.read_table(out / name).equals(table)
    assert read_manifest(out)["spec_hash"] == grown.hash
    run_experiment(grown, tmp_path / "clean", quiet=True)
    assert stable(read_results(out)).equals(stable(read_results(tmp_path / "clean")))


def test_the_experiment_hash_ignores_lists_that_only_add_keys(spec_file):
    base = load_experiment(spec_file(seeds=1))
    same = [dict(seeds=[0, 5]), dict(hands=["bh3", "sah"]), dict(objects=["bottle_60"]),
            dict(grasp_types=["power"])]
    other = [dict(name="x"), dict(trial={"accel": 5.0}), dict(plan="library"),
             dict(sweep={"accel": [9.81]})]
    for fields in same:
        assert experiment_hash(load_experiment(spec_file(**fields))) == experiment_hash(base)
    for fields in other:
        assert experiment_hash(load_experiment(spec_file(**fields))) != experiment_hash(base)
