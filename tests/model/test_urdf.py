"""The one URDF writer and reader: a generated hand reads back as written."""

import numpy as np
import pytest

from graspsim.errors import SpecError
from graspsim.hands import load_hand
from graspsim.hands.urdf import write_urdf
from graspsim.model.text import fmt
from graspsim.model.urdf import read_urdf


@pytest.mark.parametrize("name", ["bh3", "sah", "human"])
def test_a_generated_hand_reads_back_joint_for_joint(name, tmp_path):
    hand = load_hand(name)
    path = tmp_path / "hand.urdf"
    path.write_text(write_urdf(hand))
    model = read_urdf(path)
    assert model.root == hand.palm_link
    assert [j.name for j in model.joints] == [j.name for j in hand.all_joints]
    for j, spec in zip(model.joints, hand.all_joints, strict=True):
        assert (j.parent, j.child) == (spec.parent, spec.child)
        assert np.allclose(j.xyz, spec.origin_xyz) and np.allclose(j.rpy, spec.origin_rpy)
        if spec.type != "fixed":
            assert j.lower == pytest.approx(spec.lower) and j.upper == pytest.approx(spec.upper)
    mimics = {j.name: j.mimic[0] for j in model.joints if j.mimic}
    assert mimics == {k: c.follows for k, c in hand.couplings.items()}
    palm = model.links[hand.palm_link]
    assert palm.inertial.mass == pytest.approx(hand.links[hand.palm_link].mass, rel=1e-9)
    assert len(palm.visuals) == len(hand.links[hand.palm_link].visuals)


def test_writing_is_deterministic_and_uses_one_formatter():
    hand = load_hand("bh3")
    assert write_urdf(hand) == write_urdf(hand)
    assert fmt(-1e-13) == "0" and fmt(1 / 3) == "0.3333333333" and fmt(1 / 3, 7) == "0.3333333"


def test_a_bad_number_names_the_element(tmp_path):
    path = tmp_path / "bad.urdf"
    path.write_text('<robot name="r"><link name="a"/><link name="b"/>'
                    '<joint name="j" type="revolute"><parent link="a"/><child link="b"/>'
                    '<origin xyz="0 0" rpy="0 0 0"/></joint></robot>')
    with pytest.raises(SpecError) as info:
        read_urdf(path)
    assert info.value.field == "joint[0] j.origin.xyz"
