"""Plan files: round trip in the object frame, validation naming the field, no overwrite."""

import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.errors import GraspSimError, SpecError
from graspsim.hands import load_hand
from graspsim.sim.plan_file import PlanRecord, load_plan, plan_library, record_from_plan, save_plan
from graspsim.sim.planner import GraspPlan


def _plan():
    quat = Rotation.from_euler("xyz", [0.3, -0.2, 1.0]).as_quat()
    return GraspPlan({"index.inner": 0.2}, {"index.inner": 0.9}, np.array([0.1, -0.05, 0.2]),
                     quat, np.array([0.0, 0.0, -1.0]), 0.05, 0.5, "force")


def test_round_trip_follows_the_object(tmp_path):
    rest = (np.array([0.0, 0.0, 0.02]), Rotation.from_euler("z", 30, degrees=True).as_quat())
    rec = record_from_plan(_plan(), "sah", "pen_cap", "chuck", rest, stage1_score=1.5,
                           epsilon=0.07, touching=("thumb", "index"), success=1.0, seeds=4)
    path = save_plan(rec, tmp_path / "p.json")
    back = load_plan(path, load_hand("sah"))
    plan = back.to_plan(rest)
    assert np.allclose(plan.palm_position, _plan().palm_position)
    assert np.allclose(Rotation.from_quat(plan.palm_orientation).as_matrix(),
                       Rotation.from_quat(_plan().palm_orientation).as_matrix())
    assert plan.grip == "force" and plan.sweep_time == 0.5 and plan.closed == {"index.inner": 0.9}
    # the object 10 cm further along x: the palm follows it
    moved = back.to_plan((rest[0] + [0.1, 0, 0], rest[1]))
    assert np.allclose(moved.palm_position - plan.palm_position, [0.1, 0, 0])
    with pytest.raises(GraspSimError, match="exists"):
        save_plan(rec, path)
    save_plan(rec, path, force=True)


@pytest.mark.parametrize("key, value, field", [
    ("format", "other 1", "format"), ("palm_quat", [0, 0, 0, 2], "palm_quat"),
    ("grip", "squish", "grip"), ("standoff", "far", "standoff"),
    ("closed", {"index.inner": float("nan")}, "closed"), ("grasp_type", "fist", "grasp_type"),
    ("preshape", {"nose.flex": 0.1}, "preshape.nose.flex"), ("hand", "bh3", "hand"),
])
def test_bad_plan_files_name_the_field(tmp_path, key, value, field):
    rest = (np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))
    rec = record_from_plan(_plan(), "sah", "pen_cap", "chuck", rest, stage1_score=1.0,
                           epsilon=0.1, touching=(), success=0.5, seeds=4)
    data = rec.to_dict()
    data[key] = value
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    with pytest.raises(SpecError) as err:
        load_plan(path, load_hand("sah"))
    assert str(path) in str(err.value) and field in str(err.value)


def test_every_shipped_plan_loads_for_its_hand():
    found = 0
    for name in ("human", "sah", "bh3"):
        hand = load_hand(name)
        for path in sorted(plan_library(hand).glob("*.json")):
            rec = load_plan(path, hand)
            assert isinstance(rec, PlanRecord)
            assert path.name == f"{rec.object}__{rec.grasp_type}.json"
            found += 1
    assert found >= 30
