"""Contract tests over every hand folder in models/."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspsim.assets import data_dir
from graspsim.hands import list_hands, load_hand
from graspsim.hands.human import human_hand_yaml
from graspsim.hands.kinematics import HandKinematics
from graspsim.hands.urdf import write_urdf
from graspsim.types import CYBERGLOVE22_CHANNELS, GRASP_TYPES

HANDS = sorted(p.name for p in data_dir("models").iterdir() if (p / "hand.yaml").is_file())
EXPECTED_DOF = {"sah": 13, "bh3": 9, "human": 22}


def test_shipped_hands_listed():
    assert {"sah", "bh3", "human"} <= set(list_hands())
    assert HANDS == list_hands()


@pytest.mark.parametrize("name", HANDS)
def test_hand_loads_with_contract(name):
    hand = load_hand(name)
    assert hand.urdf_path.is_absolute() and hand.urdf_path.is_file()
    if name in EXPECTED_DOF:
        assert len(hand.independent_joints) == EXPECTED_DOF[name]
    assert set(hand.poses) >= {"zero", "open", "closed"}
    assert hand.grasps and set(hand.grasps) <= set(GRASP_TYPES)
    for g in hand.grasps.values():
        assert set(g.preshape) <= set(hand.independent_joints)
        assert g.closed
    assert np.all(hand.lower <= hand.upper)
    assert abs(np.linalg.norm(hand.approach_axis) - 1) < 1e-9
    for posture in hand.poses.values():
        q = hand.expand(posture)
        assert np.all(q >= hand.lower) and np.all(q <= hand.upper)


@pytest.mark.parametrize("name", HANDS)
def test_urdf_regenerates_byte_identically(name):
    hand = load_hand(name, write_urdf=False)
    if hand.generated:
        assert write_urdf(hand) == hand.urdf_path.read_text()


@pytest.mark.parametrize("name", [h for h in HANDS if h.startswith("human")])
def test_human_yaml_regenerates_from_its_parameters(name):
    hand = load_hand(name)
    p = hand.human_params
    text = human_hand_yaml(name=hand.name, hand_length=p["hand_length"],
                           bone_lengths=p["bone_lengths"], alpha_deg=p["alpha_deg"],
                           gamma_deg=p["gamma_deg"])
    assert text == hand.source.read_text()
    assert set(hand.joint_names) == set(CYBERGLOVE22_CHANNELS)
    assert hand.human_length == p["hand_length"]


def test_sah_follows_table_ii():
    hand = load_hand("sah")
    fingers = ("thumb", "index", "middle", "ring")
    per_finger = ("abduction", "inner", "outer")
    expected = ["thumb.roll"] + [f"{f}.{j}" for f in fingers for j in per_finger]
    assert list(hand.independent_joints) == expected
    assert [f.name for f in hand.fingers] == list(fingers)
    for f in fingers:
        c = hand.couplings[f"{f}.distal"]
        assert (c.follows, c.ratio) == (f"{f}.outer", 1.0)
    assert np.degrees(hand.joint("thumb.roll").upper) == pytest.approx(90)
    assert hand.joint("index.abduction").origin_xyz == pytest.approx((-0.003, 0.04025, 0.15584))


def test_sah_coupling_in_expand_moves_distal_with_outer():
    hand = load_hand("sah")
    q = hand.expand({"index.outer": 0.9})
    assert q[hand.joint_names.index("index.distal")] == pytest.approx(0.9)


def test_bh3_fingers_identical_and_documented():
    hand = load_hand("bh3")
    assert len(hand.fingers) == 3 and all(len(f.joints) == 3 for f in hand.fingers)
    assert "ASSUMPTION" in hand.source.read_text()
    assert "not the barrett" in hand.description.lower()
    lengths = {tuple(hand.joint(j).origin_xyz for j in f.joints[1:]) for f in hand.fingers}
    assert len(lengths) == 1


def test_bh3_thumb_opposes_fingers_when_closing():
    """Closing brings the thumb tip toward the index and middle tips."""
    hand = load_hand("bh3")
    kin = HandKinematics(hand)
    def spread(q):
        tips = kin.fingertip_positions(q)
        return np.linalg.norm(tips[0] - (tips[1] + tips[2]) / 2)
    assert spread(hand.posture("closed")) < 0.5 * spread(hand.posture("zero"))


def _angle_errors(r_numpy: np.ndarray, quats: np.ndarray) -> np.ndarray:
    return (Rotation.from_matrix(r_numpy).inv() * Rotation.from_quat(quats)).magnitude()


@pytest.mark.parametrize("name", HANDS)
def test_fk_agrees_with_pybullet(name):
    from graspsim.sim.inspect import LoadedHand

    hand = load_hand(name)
    rng = np.random.default_rng(7)
    n = 1000
    q = rng.uniform(hand.lower, hand.upper, size=(n, len(hand.joint_names)))
    poses = HandKinematics(hand).link_poses(q)
    pos_err = ang_err = 0.0
    with LoadedHand(hand) as loaded:
        bullet = {link: ([], []) for link in hand.link_names}
        for i in range(n):
            loaded.set_joints(q[i])
            for link, (p, quat) in loaded.link_frames().items():
                bullet[link][0].append(p)
                bullet[link][1].append(quat)
    for link, (ps, qs) in bullet.items():
        pos_err = max(pos_err, float(np.abs(poses[link][:, :3, 3] - np.array(ps)).max()))
        ang_err = max(ang_err, float(_angle_errors(poses[link][:, :3, :3], np.array(qs)).max()))
    assert pos_err < 1e-4 and ang_err < 1e-3, (pos_err, ang_err)


@pytest.mark.parametrize("name", HANDS)
def test_coupling_honoured_in_pybullet(name):
    """Set the follower through hand.expand; PyBullet's tip frames then match numpy FK."""
    from graspsim.sim.inspect import LoadedHand

    hand = load_hand(name)
    rng = np.random.default_rng(3)
    ind = rng.uniform(0.2, 0.8, size=(5, len(hand.independent_joints)))
    lo = np.array([hand.joint(j).lower for j in hand.independent_joints])
    hi = np.array([hand.joint(j).upper for j in hand.independent_joints])
    q = hand.expand(lo + ind * (hi - lo))
    kin = HandKinematics(hand)
    with LoadedHand(hand) as loaded:
        for row in q:
            loaded.set_joints(row)
            for follower, c in hand.couplings.items():
                got = loaded.joint_state(follower)
                lead = loaded.joint_state(c.follows)
                assert got == pytest.approx(np.clip(c.ratio * lead + c.offset,
                                                    hand.joint(follower).lower,
                                                    hand.joint(follower).upper), abs=1e-9)
            frames = loaded.link_frames()
            poses = kin.link_poses(row)
            for f in hand.fingers:
                assert np.abs(frames[f.tip_link][0] - poses[f.tip_link][:3, 3]).max() < 1e-6
