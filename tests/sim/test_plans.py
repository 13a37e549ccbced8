"""Default grasp plans: per-grasp approach data from hand.yaml, validation of that data."""

import shutil

import numpy as np
import pytest
import yaml
from scipy.spatial.transform import Rotation

from graspsim.errors import SpecError
from graspsim.hands import load_hand
from graspsim.scene import load_object
from graspsim.sim.planner import APPROACH, approach_rule, plan_grasp
from graspsim.sim.world import World


@pytest.fixture(scope="module")
def sah_bar():
    with World() as world:
        world.add_hand(load_hand("sah"))
        world.add_object(load_object("handle_bar"))
        yield world


def test_hand_overrides_replace_the_table_rule(sah_bar):
    hand = sah_bar.hand
    rule = approach_rule(hand, "hook")
    assert rule.orient == "palm_up" and rule.move == "fingers"
    assert rule.offset == pytest.approx(hand.grasps["hook"].approach["offset"])
    assert APPROACH["hook"].offset is None  # the shared table is untouched
    assert approach_rule(hand, "chuck") == APPROACH["chuck"]  # no entry: the table rule


def test_offset_puts_the_target_at_that_palm_point(sah_bar):
    plan = plan_grasp(sah_bar, "hook")
    obj = sah_bar.object
    rot = Rotation.from_quat(plan.palm_orientation).as_matrix()
    target = plan.palm_position + rot @ np.asarray(approach_rule(sah_bar.hand, "hook").offset)
    # hook target: 12 mm below the top of the bar, over its centre
    top = obj.trimesh().vertices[:, 2].max() + obj.rest_pose[0][2]
    assert target[2] == pytest.approx(top - 0.012, abs=1e-6)
    assert rot[:, 0] @ [0, 0, 1.0] == pytest.approx(1.0)  # palm_up: palm normal points up
    # move "fingers": the approach runs along the pointing fingers, horizontally
    assert abs(plan.approach[2]) < 1e-9 and plan.approach @ rot[:, 2] > 0.9


@pytest.mark.parametrize("entry, field", [
    ({"orient": "sideways"}, "grasps.hook.approach.orient"),
    ({"offset": [0.01, 0.0]}, "grasps.hook.approach.offset"),
    ({"flip": "yes"}, "grasps.hook.approach.flip"),
    ({"speed": 2.0}, "grasps.hook.approach.speed"),
])
def test_malformed_approach_data_is_refused(tmp_path, entry, field):
    src = load_hand("bh3").source.parent
    dst = tmp_path / "bh3"
    shutil.copytree(src, dst)
    data = yaml.safe_load((dst / "hand.yaml").read_text())
    data["grasps"]["hook"]["approach"] = entry
    (dst / "hand.yaml").write_text(yaml.safe_dump(data, sort_keys=False))
    with pytest.raises(SpecError) as err:
        load_hand(dst / "hand.yaml")
    assert field in str(err.value)
