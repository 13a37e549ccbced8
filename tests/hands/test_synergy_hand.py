"""Synergy-actuated hands (seed 000 §IV.C): every joint driven by 3 (or 2) PMD motors."""

import numpy as np
import pytest

from graspsim.assets import data_dir
from graspsim.errors import SpecError
from graspsim.hands import load_hand
from graspsim.hands.kinematics import HandKinematics
from graspsim.hands.synergy import parse_synergies
from graspsim.hands.synergy_build import write_synergy_hand
from graspsim.mapping.joints import compile_mapping
from graspsim.pmd.basis import load_basis

IND = load_hand("sah").independent_joints


@pytest.fixture(scope="module")
def hand():
    return load_hand("sah_pmd3")


def _off_synergies(hand, x, q_full):
    """How far q's independent joints are from clip(motors' posture nearest to x)."""
    idx = [hand.joint_names.index(n) for n in hand.independent_joints]
    syn = hand.synergies
    reach = np.clip(syn.independent(syn.inputs(x)), hand.lower[idx], hand.upper[idx])
    return np.abs(reach - q_full[..., idx]).max()


def _vector(hand, posture):
    return np.array([posture.get(j, 0.0) for j in hand.independent_joints])


def test_shipped_variant_is_the_sah_with_three_motors(hand):
    assert hand.synergies.names == ("synergy.1", "synergy.2", "synergy.3")
    assert hand.independent_joints == IND and hand.summary()["dof"] == 3
    basis = load_basis(data_dir("models") / "sah" / "pmd")
    assert np.allclose(hand.synergies.matrix, basis.components[:3], atol=1e-6)
    lo, hi = basis.box(3)
    assert np.allclose(hand.synergies.lower, lo, atol=1e-6)
    assert np.allclose(hand.synergies.upper, hi, atol=1e-6)
    assert load_hand("sah_pmd2").summary()["dof"] == 2


def test_expand_keeps_every_posture_on_what_the_motors_reach(hand):
    rng = np.random.default_rng(0)
    x = rng.uniform(-0.2, 1.3, (200, len(IND)))
    q = hand.expand(x)
    assert _off_synergies(hand, x, q) < 1e-12
    assert np.abs(q - load_hand("sah").expand(x)).max() > 0.3  # the SAH alone would not
    s = rng.uniform(hand.synergies.lower, hand.synergies.upper, (50, 3))
    exact = hand.synergies.independent(s)
    idx = [hand.joint_names.index(n) for n in IND]
    inside = np.all((exact >= hand.lower[idx]) & (exact <= hand.upper[idx]), axis=1)
    assert inside.sum() > 5
    assert np.allclose(hand.expand(exact[inside])[:, idx], exact[inside])  # reachable: kept
    for g in hand.grasps.values():  # planned postures are reachable ones
        assert _off_synergies(hand, _vector(hand, g.closed), hand.expand(g.closed)) < 1e-12
    human = np.random.default_rng(1).uniform(0, 1.2, (20, 22))
    mapping = compile_mapping(hand)  # the mapping too
    direct = mapping.matrix @ human.T
    x = np.clip(direct.T + mapping.offset, *mapping._independent_limits())
    assert _off_synergies(hand, x, mapping.full(human)) < 1e-12


def test_synergy_kinematics_agree_with_pybullet(hand):
    from graspsim.sim.inspect import LoadedHand

    rng = np.random.default_rng(2)
    s = rng.uniform(hand.synergies.lower, hand.synergies.upper, (40, 3))
    q = hand.expand(hand.synergies.independent(s))
    poses = HandKinematics(hand).link_poses(q)
    with LoadedHand(hand) as loaded:
        for i, row in enumerate(q):
            loaded.set_joints(row)
            for link, (p, _) in loaded.link_frames().items():
                assert np.abs(poses[link][i, :3, 3] - p).max() < 1e-6, link


def test_simulation_motors_reach_the_synergy_posture(hand):
    from graspsim.sim.world import World

    world = World()
    try:
        world.add_hand(hand)
        target = hand.expand(hand.grasps["cylindrical"].closed)
        world.set_joint_targets(hand.grasps["cylindrical"].closed)
        world.step(480)
        got = world.joint_array()
    finally:
        world.close()
    assert np.abs(got - target).max() < 0.03
    closed = _vector(hand, hand.grasps["cylindrical"].closed)
    assert _off_synergies(hand, closed, got) < 0.03


def test_rebuild_is_byte_identical_and_refuses_to_overwrite(tmp_path, hand):
    basis = load_basis(data_dir("models") / "sah" / "pmd")
    variant = write_synergy_hand(load_hand("sah"), basis, 3, tmp_path / "sah_pmd3")
    assert variant.source.read_text() == hand.source.read_text()
    assert variant.urdf_path.read_text() == hand.urdf_path.read_text()
    with pytest.raises(SpecError, match="--force"):
        write_synergy_hand(load_hand("sah"), basis, 3, tmp_path / "sah_pmd3")
    with pytest.raises(SpecError, match="does not fit"):
        write_synergy_hand(load_hand("bh3"), basis, 3, tmp_path / "x")
    with pytest.raises(SpecError, match="synergy hand already"):
        write_synergy_hand(hand, basis, 3, tmp_path / "y")


def _section(**changes):
    sec = {"units": "rad", "origin": {j: 0.1 for j in IND},
           "motors": [{"name": "a", "range": [-1, 1], "direction": {"index.inner": 1.0}},
                      {"name": "b", "range": [-1, 1], "direction": {"ring.inner": 1.0}}]}
    sec.update(changes)
    return sec


@pytest.mark.parametrize("section,field", [
    (_section(units="deg"), "synergies.units"),
    (_section(motors=[]), "synergies.motors"),
    (_section(motors=[{"name": "a", "range": [1, -1], "direction": {"index.inner": 1}}]),
     "synergies.motors[0].range"),
    (_section(motors=[{"name": "a", "range": [-1, 1], "direction": {"pinky.x": 1}}]),
     "synergies.motors[0].direction.pinky.x"),
    (_section(motors=[{"name": "a", "range": [-1, 1], "direction": {"index.inner": 1}},
                      {"name": "b", "range": [-1, 1], "direction": {"index.inner": 2}}]),
     "synergies.motors"),
    (_section(origin={"index.inner": 0.0}), "synergies.origin"),
    (_section(origin={**{j: 0.0 for j in IND}, "ring.inner": "x"}), "synergies.origin.ring"),
])
def test_bad_synergy_sections_name_the_field(section, field):
    with pytest.raises(SpecError, match=field.replace("[", r"\[").replace("]", r"\]")) as err:
        parse_synergies("hand.yaml", section, IND)
    assert "hand.yaml" in str(err.value)
    assert parse_synergies("hand.yaml", _section(), IND).names == ("a", "b")


def test_hands_check_reports_the_motors_as_the_actuated_dof(capsys):
    from graspsim.cli import main
    from graspsim.sim.inspect import check_hand

    for name, motors in (("sah_pmd3", 3), ("sah_pmd2", 2), ("sah", 0)):
        report = check_hand(load_hand(name))
        assert report["dof"] == (motors or 13) and report["independent_joints"] == 13
        assert len(report["motors"]) == motors and report["joints"] == 17
    assert main(["hands", "check", "sah_pmd3"]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first.startswith("sah_pmd3: 3 actuated DOF (3 synergy motors driving 13 coupled "
                            "joints), 17 joints")
