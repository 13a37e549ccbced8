"""A hand given as an existing URDF with a <mimic> joint and a fixed tip link."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.errors import SpecError
from graspsim.hands import load_hand
from graspsim.hands.kinematics import HandKinematics

INERTIA = '<inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/>'
URDF = f"""<?xml version="1.0"?>
<robot name="gripper">
  <link name="base"><inertial><mass value="0.3"/>{INERTIA}</inertial>
    <collision><geometry><box size="0.04 0.06 0.02"/></geometry></collision></link>
  <link name="left">
    <inertial><mass value="0.05"/>{INERTIA}</inertial>
    <collision><origin xyz="0 0 0.025"/>
      <geometry><box size="0.01 0.01 0.05"/></geometry></collision></link>
  <link name="right">
    <inertial><mass value="0.05"/>{INERTIA}</inertial>
    <collision><origin xyz="0 0 0.025"/>
      <geometry><box size="0.01 0.01 0.05"/></geometry></collision></link>
  <link name="left_tip">
    <inertial><mass value="0.01"/>{INERTIA}</inertial></link>
  <joint name="left_joint" type="revolute"><parent link="base"/><child link="left"/>
    <origin xyz="0 0.02 0.01" rpy="0.1 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.8" effort="2" velocity="1"/></joint>
  <joint name="left_tip_joint" type="fixed"><parent link="left"/><child link="left_tip"/>
    <origin xyz="0 0 0.05" rpy="0 0.2 0"/></joint>
  <joint name="right_joint" type="revolute"><parent link="base"/><child link="right"/>
    <origin xyz="0 -0.02 0.01"/><axis xyz="-1 0 0"/>
    <limit lower="-0.5" upper="0.8" effort="2" velocity="1"/>
    <mimic joint="left_joint" multiplier="1" offset="0"/></joint>
</robot>
"""

YAML = """name: gripper
urdf: gripper.urdf
palm_link: base
approach_axis: [0, 0, 1]
fingers:
  - {name: left, tip: {link: left_tip, point: [0, 0, 0]}}
  - {name: right, tip: {link: right, point: [0, 0, 0.05]}}
poses: {open: {left_joint: -0.3}, closed: {left_joint: 0.6}}
grasps:
  hook: {preshape: {}, closed: {left_joint: 0.5}}
  power: {preshape: {}, closed: {left_joint: 0.5}}
  cylindrical: {preshape: {}, closed: {left_joint: 0.5}}
  lateral_pinch: {preshape: {}, closed: {left_joint: 0.5}}
  chuck: {preshape: {}, closed: {left_joint: 0.5}}
mapping: {}
"""


@pytest.fixture
def gripper(tmp_path):
    (tmp_path / "gripper.urdf").write_text(URDF)
    (tmp_path / "hand.yaml").write_text(YAML)
    return tmp_path


def test_external_urdf_hand_honours_mimic(gripper):
    hand = load_hand(gripper)
    assert not hand.generated and hand.urdf_path == (gripper / "gripper.urdf").resolve()
    assert hand.joint_names == ("left_joint", "right_joint")
    assert hand.independent_joints == ("left_joint",)
    assert hand.couplings["right_joint"].follows == "left_joint"
    assert hand.fingers[0].joints == ("left_joint",)
    q = hand.expand({"left_joint": 0.4})
    assert q.tolist() == pytest.approx([0.4, 0.4])


def test_external_urdf_fk_matches_pybullet_including_fixed_link(gripper):
    from graspsim.sim.inspect import LoadedHand

    hand = load_hand(gripper)
    rng = np.random.default_rng(1)
    ind = rng.uniform(-0.5, 0.8, size=(50, 1))
    q = hand.expand(ind)
    poses = HandKinematics(hand).link_poses(q)
    with LoadedHand(hand) as loaded:
        for i in range(len(q)):
            loaded.set_joints(q[i])
            assert loaded.joint_state("right_joint") == pytest.approx(q[i, 0])
            for link, (p, quat) in loaded.link_frames().items():
                assert np.abs(poses[link][i, :3, 3] - p).max() < 1e-6
                rel = Rotation.from_matrix(poses[link][i, :3, :3]).inv() * Rotation.from_quat(quat)
                assert rel.magnitude() < 1e-6
    tips = HandKinematics(hand).fingertip_positions(q)
    assert tips.shape == (50, 2, 3)


def test_external_urdf_wrong_palm_link(gripper):
    (gripper / "hand.yaml").write_text(YAML.replace("palm_link: base", "palm_link: left"))
    with pytest.raises(SpecError) as info:
        load_hand(gripper)
    assert info.value.field == "palm_link"


def test_external_urdf_missing_file(gripper):
    (gripper / "gripper.urdf").unlink()
    with pytest.raises(SpecError) as info:
        load_hand(gripper)
    assert info.value.field == "urdf"
