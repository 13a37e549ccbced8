"""Designs as hand folders: values land at their paths, `hands check` accepts the folder,
synergy motors come from the base's PMD basis, and constraints reject what they should."""

from __future__ import annotations

import yaml
from design_helpers import TINY, write_spec

from graspsim.cli import main
from graspsim.design.build import base_values, check_design, write_design
from graspsim.design.constraints import hand_span, violations
from graspsim.design.evaluate import REJECTED, evaluate_design
from graspsim.design.objective import Engine
from graspsim.design.spec import load_design


def test_values_land_at_their_paths_and_hands_check_accepts(tiny_spec, tmp_path, capsys):
    spec = load_design(tiny_spec)
    assert base_values(spec) == {"spread": 1.0, "thumb_pitch": -60.0}
    folder = tmp_path / "hands" / "d7"
    hand = write_design(spec, {"spread": 1.2, "thumb_pitch": -55.0}, folder)
    data = yaml.safe_load((folder / "hand.yaml").read_text())
    fingers = {f["name"]: f for f in data["fingers"]}
    assert fingers["index"]["joints"][0]["origin"]["xyz"][1] == 0.021 * 1.2
    assert fingers["middle"]["joints"][0]["origin"]["xyz"][1] == -0.021 * 1.2
    assert fingers["thumb"]["joints"][0]["origin"]["rpy"][1] == -55.0
    assert data["name"] == hand.name == "d7"
    report = check_design(folder)
    assert report["dof"] == 9 and report["self_collisions"]["zero"] == []
    assert main(["hands", "check", str(folder)]) == 0
    assert "d7: 9 actuated DOF" in capsys.readouterr().out


def test_synergy_motors_make_an_m_motor_variant(tmp_path):
    text = TINY.replace("objective:", "  motors: {synergies: true, range: [2, 4]}\nobjective:")
    spec = load_design(write_spec(tmp_path, text))
    folder = tmp_path / "d3"
    write_design(spec, {"spread": 1.0, "thumb_pitch": -60.0, "motors": 3}, folder)
    report = check_design(folder)
    assert report["motors"] == ["synergy.1", "synergy.2", "synergy.3"]
    assert report["dof"] == 3 and report["independent_joints"] == 9


def test_converging_fingers_collide_at_the_open_pose(tiny_spec, tmp_path):
    """The BH3's open pose turns index and middle toward each other: they meet unless spread."""
    spec = load_design(tiny_spec)
    apart = write_design(spec, {"spread": 1.2, "thumb_pitch": -60.0}, tmp_path / "apart")
    close = write_design(spec, {"spread": 0.3, "thumb_pitch": -60.0}, tmp_path / "close")
    assert violations(spec, apart, 0.5) == []
    broken = violations(spec, close, 0.5)
    assert len(broken) == 1 and broken[0].startswith("self-collision at pose open: index")


def test_size_and_mass_budgets(tmp_path):
    spec = load_design(write_spec(tmp_path, TINY + "constraints: {max_span: 0.15, "
                                                  "max_mass: 0.5}\n"))
    hand = write_design(spec, {"spread": 1.2, "thumb_pitch": -60.0}, tmp_path / "d")
    span = hand_span(hand, hand.posture("open"))
    assert 0.15 < span < 0.3
    assert violations(spec, hand, 0.4) == [f"span {span:.3f} m > max_span 0.150 m"]
    assert violations(spec, hand, 0.6)[1] == "mass 0.600 kg > max_mass 0.500 kg"


def test_a_rejected_design_runs_no_trial(tiny_spec, tmp_path):
    spec = load_design(tiny_spec)
    out = evaluate_design(spec, {"spread": 0.3, "thumb_pitch": -60.0}, "d0", tmp_path, Engine())
    assert out.rejected.startswith("self-collision") and out.score == REJECTED
    assert out.tally.trials == 0 and not (tmp_path / "trials").exists()


def test_a_hand_the_loader_refuses_is_rejected_with_its_reason(tmp_path):
    """A thumb lateral upper limit below its lower one (-20 degrees): the loader says no."""
    text = TINY.replace("objective:", "  lateral_max: {path: "
                        "\"fingers[thumb].joints[thumb.lateral].limits[1]\", range: [-40, 30]}"
                        "\nobjective:")
    spec = load_design(write_spec(tmp_path, text))
    out = evaluate_design(spec, {"spread": 1.2, "thumb_pitch": -60.0, "lateral_max": -30.0},
                          "d0", tmp_path, Engine())
    assert out.rejected.startswith("invalid hand: ") and out.score == REJECTED
    assert out.tally.trials == 0


def test_penalties_count_actuators_joints_and_mass(tmp_path):
    from graspsim.design.evaluate import Outcome, penalty

    text = TINY.replace("  seeds: 1\n", "  seeds: 1\n  penalties: {motors: 0.02, dof: 0.01, "
                                          "mass: 0.1}\n", 1)
    spec = load_design(write_spec(tmp_path, text))
    synergy = Outcome("a", {}, dof=3, motors=3, mass=0.5, joints=9)
    direct = Outcome("b", {}, dof=9, motors=0, mass=0.5, joints=9)
    assert abs(penalty(spec, synergy) - (0.06 + 0.09 + 0.05)) < 1e-12
    assert abs(penalty(spec, direct) - (0.18 + 0.09 + 0.05)) < 1e-12


def test_a_designs_score_is_its_training_success_less_its_penalty(tmp_path, monkeypatch):
    """The score the sampler sees and the pruner's running score both subtract the penalty."""
    import graspsim.design.evaluate as evaluate
    from graspsim.design.objective import Tally

    text = TINY.replace("  seeds: 1\n", "  seeds: 1\n  penalties: {dof: 0.01}\n", 1)
    spec = load_design(write_spec(tmp_path, text))
    seen = []

    def fake_score_hand(spec, hand, objects, seeds, grasp_types, folder, engine, step=None):
        tally = Tally()
        for k, obj in enumerate(objects, 1):
            tally.add(obj, "chuck", k % 2 == 1)  # every other object held
            if step is not None and not step(k, tally):
                return tally, k
        return tally, len(objects)

    monkeypatch.setattr(evaluate, "score_hand", fake_score_hand)
    out = evaluate_design(spec, {"spread": 1.2, "thumb_pitch": -60.0}, "d1", tmp_path, Engine(),
                          after_object=lambda k, score: seen.append(score) or True)
    cost = evaluate.penalty(spec, out)
    assert cost > 0 and out.tally.trials > 0
    assert abs(out.score - (out.tally.rate - cost)) < 1e-12 and out.score < out.tally.rate
    assert abs(seen[0] - (1.0 - cost)) < 1e-12  # the first object held: its running score
