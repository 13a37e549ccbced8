"""Direct joint mapping: data-driven, limits and couplings respected, tuning improves agreement."""

import numpy as np
import pytest

from graspsim.errors import SpecError
from graspsim.hands import load_hand
from graspsim.mapping.agreement import fingertip_agreement, tune_mapping
from graspsim.mapping.joints import compile_mapping
from graspsim.types import CYBERGLOVE22_CHANNELS

ROBOTS = ("sah", "bh3")


def _human_postures(human, n, rng):
    lo = np.array([human.joint(c).lower for c in CYBERGLOVE22_CHANNELS])
    hi = np.array([human.joint(c).upper for c in CYBERGLOVE22_CHANNELS])
    return rng.uniform(lo, hi, size=(n, 22))


@pytest.mark.parametrize("name", ROBOTS)
def test_mapping_respects_limits_and_couplings(name):
    hand = load_hand(name)
    mapping = compile_mapping(hand)
    rng = np.random.default_rng(1)
    # far outside any human range, so clipping must act
    angles = rng.uniform(-4, 4, size=(300, 22))
    full = mapping.full(angles)
    assert np.all(full >= hand.lower - 1e-12) and np.all(full <= hand.upper + 1e-12)
    ind = [hand.joint_names.index(n) for n in hand.independent_joints]
    q = mapping.independent(angles)  # the independent targets are clipped on their own too
    assert np.all(q >= hand.lower[ind] - 1e-12) and np.all(q <= hand.upper[ind] + 1e-12)
    assert np.any(q == hand.lower[ind]) and np.any(q == hand.upper[ind])
    for follower, c in hand.couplings.items():
        i, j = hand.joint_names.index(follower), hand.joint_names.index(c.follows)
        expect = np.clip(c.ratio * full[:, j] + c.offset, hand.lower[i], hand.upper[i])
        np.testing.assert_allclose(full[:, i], expect)


def test_sah_follows_seed000_mapping():
    hand = load_hand("sah")
    mapping = compile_mapping(hand)
    angles = np.zeros(22)
    angles[CYBERGLOVE22_CHANNELS.index("index.mcp")] = 0.5
    angles[CYBERGLOVE22_CHANNELS.index("middle_index.abduction")] = 0.1
    q = dict(zip(hand.independent_joints, mapping.independent(angles), strict=True))
    assert q["index.inner"] == pytest.approx(0.5)
    assert q["index.abduction"] == pytest.approx(-0.1)  # SAH axis points the other way
    assert q["middle.abduction"] == 0.0  # fixed, as in seed 000


def test_gain_weights_and_offset_combine_as_documented():
    """independent = clip(gain * sum(w_i * human_i) + offset), checked against the formula."""
    hand = load_hand("bh3")
    joints = dict(hand.mapping["joints"])
    joints["index.proximal"] = {"from": {"index.mcp": 0.5, "index.pip": 0.25}, "gain": 2.0,
                             "offset": 5.0}
    mapping = compile_mapping(hand, {**hand.mapping, "units": "deg", "joints": joints})
    angles = np.zeros(22)
    mcp, pip = 0.3, 0.2
    angles[CYBERGLOVE22_CHANNELS.index("index.mcp")] = mcp
    angles[CYBERGLOVE22_CHANNELS.index("index.pip")] = pip
    q = dict(zip(hand.independent_joints, mapping.independent(angles), strict=True))
    j = hand.joint("index.proximal")
    expect = np.clip(2.0 * (0.5 * mcp + 0.25 * pip) + np.deg2rad(5.0), j.lower, j.upper)
    assert q["index.proximal"] == pytest.approx(expect)


def test_human_mapping_is_one_to_one():
    human = load_hand("human")
    mapping = compile_mapping(human)
    rng = np.random.default_rng(2)
    angles = _human_postures(human, 50, rng)
    q = mapping.full(angles)
    order = [CYBERGLOVE22_CHANNELS.index(n) for n in human.joint_names]
    np.testing.assert_allclose(q, angles[:, order])


def test_bad_mapping_sections_name_the_field():
    hand = load_hand("bh3")
    good = dict(hand.mapping)
    with pytest.raises(SpecError, match="mapping.joints.thumb.lateral.from"):
        compile_mapping(hand, {**good, "joints": {**good["joints"],
                                                  "thumb.lateral": {"from": "thumb.nope"}}})
    joints = dict(good["joints"])
    joints.pop("index.distal")
    with pytest.raises(SpecError, match="no entry for index.distal"):
        compile_mapping(hand, {**good, "joints": joints})
    with pytest.raises(SpecError, match="not an independent joint"):
        compile_mapping(hand, {**good, "joints": {**good["joints"], "nope": {"fixed": 0}}})


@pytest.mark.parametrize("name", ROBOTS)
def test_tuning_reduces_fingertip_distance(name):
    human = load_hand("human")
    mapping = compile_mapping(load_hand(name))
    rng = np.random.default_rng(3)
    angles = _human_postures(human, 30, rng) * 0.6
    tuned, before, after = tune_mapping(mapping, human, angles)
    assert after.mean_distance < 0.8 * before.mean_distance
    again = fingertip_agreement(tuned, human, angles)
    assert again.mean_distance == pytest.approx(after.mean_distance)
    # the tuned section round-trips through the loader
    recompiled = compile_mapping(mapping.hand, tuned.to_dict(units="deg"))
    np.testing.assert_allclose(recompiled.matrix, tuned.matrix, atol=1e-5)
    np.testing.assert_allclose(recompiled.offset, tuned.offset, atol=1e-6)
