"""``graspsim plan``: writes a valid plan file, refuses to overwrite it, bad names exit 2."""

import json

from graspsim.cli import main
from graspsim.hands import load_hand
from graspsim.sim.plan_file import load_plan

SMALL = ["--budget", "12", "--top-k", "1", "--seeds", "1", "--tries", "1"]


def test_plan_writes_a_file_and_refuses_to_overwrite(tmp_path, capsys):
    out = tmp_path / "cap.json"
    args = ["plan", "--hand", "sah", "--object", "pen_cap", "--grasp", "chuck", *SMALL,
            "--out", str(out), "--json"]
    assert main(args) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed[0]["wrote"] == str(out) and printed[0]["seeds"] == 1
    record = load_plan(out, load_hand("sah"))
    assert record.object == "pen_cap" and record.search["budget"] == 12
    before = out.read_text()
    assert main(args) == 2  # exists, no --force
    assert "exists" in capsys.readouterr().err and out.read_text() == before


def test_plan_rejects_unknown_grasp_and_missing_hand(capsys):
    assert main(["plan", "--hand", "sah", "--object", "pen_cap", "--grasp", "fist"]) == 2
    assert main(["plan", "--object", "pen_cap"]) == 2
    assert "fist" in capsys.readouterr().err


def test_plan_in_a_posture_space_and_its_refusals(capsys):
    base = ["plan", "--hand", "sah", "--object", "pen_cap", "--grasp", "chuck", *SMALL]
    assert main([*base, "--posture-space", "pmd:3", "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed[0]["posture_space"] == "pmd:3" and printed[0]["evaluations"] == 36  # 3 restarts
    assert main([*base, "--posture-space", "pmd"]) == 2
    assert "expected rule, joints, pmd:M, eigen:M" in capsys.readouterr().err
    assert main([*base, "--posture-space", "pmd:14"]) == 2
    assert "M must be 1..13" in capsys.readouterr().err
    assert main(["plan", "--hand", "sah_pmd3", "--object", "pen_cap", "--grasp", "chuck",
                 *SMALL, "--posture-space", "pmd:3"]) == 2
    assert "sah_pmd3 has no PMD basis" in capsys.readouterr().err


def test_plan_shows_a_progress_bar_on_a_terminal_only_and_not_with_quiet(capsys, monkeypatch):
    import sys

    base = ["plan", "--hand", "sah", "--object", "pen_cap", "--grasp", "chuck", *SMALL, "--json"]
    assert main(base) == 0  # stderr is no terminal under pytest: no bar
    assert capsys.readouterr().err == ""
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert main(base) == 0
    captured = capsys.readouterr()
    assert "100%" in captured.err and "sah/pen_cap/chuck" in captured.err
    assert json.loads(captured.out)[0]["evaluations"] == 36  # stdout stays JSON only
    assert main([*base, "--quiet"]) == 0
    assert capsys.readouterr().err == ""


def test_plan_tries_further_search_seeds_until_one_verifies_and_keeps_it(capsys):
    """bh3 key_plate pinch at a tiny budget: search seed 0 verifies 0/2, seed 1 verifies 2/2."""
    case = ["plan", "--hand", "bh3", "--object", "key_plate", "--grasp", "lateral_pinch",
            "--budget", "12", "--top-k", "1", "--seeds", "2", "--json", "--quiet"]
    assert main([*case, "--tries", "1"]) == 0
    once = json.loads(capsys.readouterr().out)[0]
    assert once["success"] == 0.0 and once["searches"] == 1
    assert main([*case, "--tries", "3"]) == 0
    tried = json.loads(capsys.readouterr().out)[0]
    assert tried["success"] == 1.0 and tried["search_seed"] == 1 and tried["searches"] == 2
