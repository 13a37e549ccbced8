"""Tree, finger, tip, role, thumb, approach-axis and palm-frame inference of `hands import`."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from graspsim.errors import SpecError
from graspsim.handimport.meshes import resolve_meshes
from graspsim.handimport.roles import infer_frame
from graspsim.handimport.tree import flatten_mimics, read_tree
from graspsim.model.transforms import rpy_to_matrix
from graspsim.model.urdf import read_urdf

ROOT = Path(__file__).resolve().parents[2]


def _frame(path):
    tree = read_tree(flatten_mimics(resolve_meshes(read_urdf(path))))
    return tree, infer_frame(tree)


def _axes(frame):
    rot = rpy_to_matrix(frame.spec.palm_frame[1])
    return rot[:, 0], rot[:, 2]  # approach (palm x), fingers (palm z) in the root frame


def test_bh3_from_its_urdf_matches_the_shipped_spec():
    from graspsim.hands import load_hand

    tree, frame = _frame(ROOT / "models/bh3/hand.urdf")
    shipped = load_hand("bh3")
    assert tree.root == "palm" and not tree.couplings and not tree.palm_joints
    assert [f.name for f in frame.spec.fingers] == [f.name for f in shipped.fingers]
    for got, want in zip(frame.spec.fingers, shipped.fingers, strict=True):
        assert got.tip_link == want.tip_link
        assert got.joints == want.joints
        np.testing.assert_allclose(got.tip_point, want.tip_point, atol=5e-4)  # tessellated cap
    roles = {n: r.role for n, r in frame.roles.items()}
    assert roles == {f"{f}.{j}": r for f in ("thumb", "index", "middle")
                     for j, r in (("lateral", "abduction"), ("proximal", "flexion"),
                                  ("distal", "flexion"))}
    approach, fingers = _axes(frame)
    np.testing.assert_allclose(approach, shipped.approach_axis, atol=1e-6)
    np.testing.assert_allclose(fingers, [0, 0, 1], atol=1e-6)
    np.testing.assert_allclose(frame.spec.palm_frame[0], [0.0125, 0.0, 0.0425], atol=1e-6)
    assert frame.opposition == {"thumb.lateral": pytest.approx(0.0)}


def test_sah_mimic_joints_are_couplings_and_its_thumb_opposes_at_full_roll():
    tree, frame = _frame(ROOT / "models/sah/hand.urdf")
    assert set(tree.couplings) == {f"{f}.distal" for f in ("thumb", "index", "middle", "ring")}
    assert tree.couplings["index.distal"].follows == "index.outer"
    assert frame.roles["thumb.roll"].role == "roll"
    assert frame.roles["index.abduction"].role == "abduction"
    assert frame.opposition["thumb.roll"] == pytest.approx(np.radians(90.0))
    np.testing.assert_allclose(_axes(frame)[0], [1, 0, 0], atol=0.05)


def test_claw3_thumb_by_opposition_and_negative_closing(fixture_urdfs):
    tree, frame = _frame(fixture_urdfs["claw3"])
    assert tree.root == "claw_base"  # a dummy base fixed to the palm is the root
    assert [f.name for f in frame.spec.fingers] == ["thumb", "index", "middle"]
    assert frame.spec.fingers[0].tip_link == "fa_link2"  # the shapeless fa_tip frame skipped
    assert "closes against the other fingers" in frame.thumb_how
    np.testing.assert_allclose(frame.spec.fingers[0].tip_point, [0, 0, 0.039], atol=1e-6)
    for name in ("fa_j1", "fb_j1", "fc_j2"):
        assert frame.roles[name].role == "flexion" and frame.roles[name].sign == -1.0
    assert frame.roles["fb_j0"].role == "abduction"
    assert {k: c.follows for k, c in tree.couplings.items()} == {
        "fa_j2": "fa_j1", "fb_j2": "fb_j1", "fc_j2": "fc_j1"}
    approach, fingers = _axes(frame)
    # the URDF's palm faces -z with the fingers along +x: closing toward negative angles
    # still puts the approach on the side the fingers close to
    np.testing.assert_allclose(approach, [0, 0, -1], atol=1e-6)
    np.testing.assert_allclose(fingers, [1, 0, 0], atol=1e-6)


def test_quad4_thumb_by_base_and_finger_order(fixture_urdfs):
    tree, frame = _frame(fixture_urdfs["quad4"])
    names = {f.name: f.tip_link for f in frame.spec.fingers}
    assert names == {"thumb": "link_14", "index": "link_3", "middle": "link_7",
                     "ring": "link_11"}
    assert "farthest from the others'" in frame.thumb_how
    assert frame.roles["joint_12"].role == "roll"
    assert frame.roles["joint_4"].role == "abduction"
    assert [frame.roles[f"joint_{k}"].role for k in (5, 6, 7)] == ["flexion"] * 3
    assert 0.3 < frame.opposition["joint_12"] < np.radians(95)  # rolled toward the fingers
    np.testing.assert_allclose(_axes(frame)[0], [1, 0, 0], atol=1e-6)


def test_penta5_five_fingers_mimic_chains_flattened(fixture_urdfs):
    tree, frame = _frame(fixture_urdfs["penta5"])
    assert [f.name for f in frame.spec.fingers] == ["thumb", "index", "middle", "ring",
                                                    "little"]
    assert [f.tip_link for f in frame.spec.fingers] == ["th_middle", "ff_link3", "mf_link3",
                                                        "rf_link3", "lf_link3"]
    # ff_j1 mimics ff_j2, which mimics ff_j3: both follow the leader ff_j3
    assert tree.couplings["ff_j1"].follows == "ff_j3"
    assert tree.couplings["ff_j2"].follows == "ff_j3"
    assert frame.thumb_how == "named so in the URDF"
    approach, fingers = _axes(frame)
    np.testing.assert_allclose(approach, [1, 0, 0], atol=1e-6)
    np.testing.assert_allclose(fingers, [0, 1, 0], atol=1e-6)


def test_mirrored_hand_keeps_the_approach_on_the_closing_side(tmp_path):
    """The same hand with every flexion axis reversed and its limits negated closes to the
    same side: the approach axis follows the closing direction, not the axis sign."""
    text = (ROOT / "models/bh3/hand.urdf").read_text()
    flipped = text.replace('<axis xyz="0 1 0"/>', '<axis xyz="0 -1 0"/>').replace(
        'lower="0" upper="1.570796327"', 'lower="-1.570796327" upper="0"')
    path = tmp_path / "flipped.urdf"
    path.write_text(flipped)
    _, frame = _frame(path)
    assert frame.roles["index.proximal"].sign == -1.0
    np.testing.assert_allclose(_axes(frame)[0], [1, 0, 0], atol=1e-6)


def test_mimic_errors_name_the_joint(tmp_path):
    text = (ROOT / "models/sah/hand.urdf").read_text()
    bad = text.replace('<mimic joint="index.outer"', '<mimic joint="index.nowhere"', 1)
    path = tmp_path / "bad.urdf"
    path.write_text(bad)
    with pytest.raises(SpecError, match="joint index.distal.mimic: mimics unknown joint"):
        flatten_mimics(read_urdf(path))
    cyc = text.replace('<mimic joint="index.outer"', '<mimic joint="middle.distal"', 1)
    cyc = cyc.replace('<mimic joint="middle.outer"', '<mimic joint="index.distal"', 1)
    path.write_text(cyc)
    with pytest.raises(SpecError, match="mimic joints form a cycle"):
        flatten_mimics(read_urdf(path))


def test_no_fingers_is_an_error(tmp_path):
    path = tmp_path / "stick.urdf"
    path.write_text('<robot name="s"><link name="a"/><link name="b"/><joint name="f" '
                    'type="fixed"><parent link="a"/><child link="b"/></joint></robot>')
    with pytest.raises(SpecError, match="stick.urdf: joint: no fingers found"):
        read_tree(read_urdf(path))
