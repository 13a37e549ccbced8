"""`graspsim hands import`: the hand.yaml it writes loads, passes `hands check`, says how each
field was found, and is not overwritten without --force."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from graspsim.cli import main
from graspsim.handimport.refine import RefineConfig
from graspsim.handimport.run import import_hand
from graspsim.hands import load_hand

ROOT = Path(__file__).resolve().parents[2]
BH3 = ROOT / "models/bh3/hand.urdf"


def test_bh3_import_passes_hands_check_and_comments_every_field(tmp_path, capsys):
    out = tmp_path / "bh3i"
    assert main(["hands", "import", str(BH3), "-o", str(out), "--no-search", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["fingers"] == ["thumb", "index", "middle"]
    fit = report["mapping_fingertip_m"]
    assert fit["after"] < fit["before"]  # the tuned mapping follows the human tips closer
    assert main(["hands", "check", str(out), "--json"]) == 0
    check = json.loads(capsys.readouterr().out)
    assert check["dof"] == 9 and check["fingers"] == ["thumb", "index", "middle"]
    text = (out / "hand.yaml").read_text()
    lines = text.splitlines()
    for key in ("urdf:", "palm_link:", "palm_frame:", "approach_axis:", "- name:", "link:",
                "point:", "poses:", "mapping:", *(f"  {g}:" for g in (
                    "hook", "power", "cylindrical", "lateral_pinch", "chuck"))):
        found = [ln for ln in lines if ln.lstrip().startswith(key.strip())]
        assert found and all("#" in ln for ln in found), key
    assert "# Not inferred:" in text and "grasps.*.approach" in text
    hand = load_hand(out)
    assert hand.grasps["power"].closed["index.proximal"] > hand.grasps["power"].preshape[
        "index.proximal"]
    assert yaml.safe_load(text)["mapping"]["fingers"] == {"thumb": "thumb", "index": "index",
                                                          "middle": "middle"}


def test_refuses_to_overwrite_without_force(tmp_path, capsys):
    out = tmp_path / "h"
    args = ["hands", "import", str(BH3), "-o", str(out), "--no-search", "--quiet"]
    assert main(args) == 0
    (out / "hand.yaml").write_text("# edited by hand\n")
    capsys.readouterr()
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "exists" in err and "--force" in err
    assert (out / "hand.yaml").read_text() == "# edited by hand\n"
    assert main([*args, "--force"]) == 0
    assert "palm_link: palm" in (out / "hand.yaml").read_text()


def test_same_urdf_same_bytes(tmp_path):
    a = import_hand(BH3, tmp_path / "a", name="x", refine=None)
    b = import_hand(BH3, tmp_path / "b", name="x", refine=None)
    assert a.hand_yaml.read_bytes() == b.hand_yaml.read_bytes()
    assert a.urdf.read_bytes() == b.urdf.read_bytes()


@pytest.mark.parametrize("name, collision, fingers", [
    ("claw3", "mesh", 3), ("quad4", "primitives", 4), ("quad4", "mesh", 4), ("penta5", "mesh", 5),
])
def test_fixture_hands_import_and_check(fixture_urdfs, tmp_path, capsys, name, collision,
                                        fingers):
    out = tmp_path / name
    assert main(["hands", "import", str(fixture_urdfs[name]), "-o", str(out), "--no-search",
                 "--collision", collision, "--quiet"]) == 0
    capsys.readouterr()
    assert main(["hands", "check", str(out), "--json"]) == 0
    check = json.loads(capsys.readouterr().out)
    assert len(check["fingers"]) == fingers
    hand = load_hand(out)
    assert len(hand.fingers) == fingers and hand.fingers[0].name == "thumb"
    urdf = (out / "hand.urdf").read_text()
    if collision == "primitives":
        assert "<mesh" not in urdf.split("<collision>", 1)[1].split("</collision>")[0]
    elif name == "quad4":
        assert 'filename="meshes/link_1.stl"' in urdf and (out / "meshes/link_1.stl").is_file()


def test_a_missing_mesh_fails_the_command_in_one_line(fixture_urdfs, tmp_path, capsys):
    import shutil

    copy = tmp_path / "quad4"
    shutil.copytree(fixture_urdfs["quad4"].parent.parent, copy)
    (copy / "meshes" / "link_9.stl").unlink()
    assert main(["hands", "import", str(copy / "urdf/quad4.urdf"), "-o",
                 str(tmp_path / "out"), "--no-search"]) == 2
    err = capsys.readouterr().err.strip()
    assert "quad4.urdf: link link_9 collision[0]: mesh" in err and "\n" not in err


def test_posture_search_on_one_case(tmp_path):
    """The planner picks the cylindrical posture (tiny budget, one object, one seed)."""
    small = RefineConfig(budget=16, search_seeds=1, trial_seeds=1, max_objects=1)
    report = import_hand(BH3, tmp_path / "s", grasp_types=["cylindrical"], refine=small)
    how = report.grasps["cylindrical"]
    assert "rule trials on bottle_60" in how and "candidates: " in how and "approach" in how
    assert "where the closed fingertips meet" in how  # the inferred offset was tried
    hand = load_hand(tmp_path / "s")
    assert list(hand.grasps) == ["cylindrical"]
    assert "held" in (tmp_path / "s" / "hand.yaml").read_text()


def test_render_compare_every_grasp_type(tmp_path):
    out = tmp_path / "h"
    import_hand(BH3, out, refine=None)
    png = tmp_path / "cmp.png"
    assert main(["hands", "render", "--compare", f"{out},bh3", "--grasp", "all", "-o",
                 str(png), "--width", "160", "--height", "160"]) == 0
    from PIL import Image

    with Image.open(png) as im:  # five rows (one per grasp type), two panels each
        assert im.size[0] == 320 and im.size[1] > 5 * 160


def test_approach_overrides_round_trip_through_hand_yaml(tmp_path):
    """A kept approach variant is written in degrees and read back in radians."""
    from graspsim.handimport.meshes import resolve_meshes
    from graspsim.handimport.postures import first_guesses, named_poses
    from graspsim.handimport.roles import infer_frame
    from graspsim.handimport.tree import read_tree
    from graspsim.handimport.writer import GraspEntry, ImportedHand, hand_yaml
    from graspsim.model.urdf import read_urdf

    tree = read_tree(resolve_meshes(read_urdf(BH3)))
    frame = infer_frame(tree, "t")
    pre, closed = first_guesses(frame, ("power",))["power"]
    entry = GraspEntry(pre, closed, "test", {"flip": True, "tilt": 0.3})
    wrap = GraspEntry(pre, closed, "test", {"offset": (0.04123, -0.0, 0.055), "flip": True})
    text = hand_yaml(ImportedHand("t", str(BH3), "mesh", "as given", tree, frame,
                                  named_poses(frame), {"power": entry, "cylindrical": wrap},
                                  None, "none"))
    (tmp_path / "hand.urdf").write_text(BH3.read_text())
    (tmp_path / "hand.yaml").write_text(text)
    assert "approach: {flip: true, tilt: 17.19}" in text
    line = next(ln for ln in text.splitlines() if "offset:" in ln and "approach:" in ln)
    assert "approach: {offset: [0.0412, 0.0, 0.055], flip: true}" in line
    assert "# offset: where the closed fingertips meet" in line  # how it was found
    hand = load_hand(tmp_path)
    assert hand.grasps["power"].approach == {"flip": True, "tilt": pytest.approx(0.3, abs=1e-4)}
    assert tuple(hand.grasps["cylindrical"].approach["offset"]) == (0.0412, 0.0, 0.055)


def test_a_hand_without_fingers_writes_nothing(tmp_path, capsys):
    path = tmp_path / "stick.urdf"
    path.write_text('<robot name="s"><link name="a"/><link name="b"/><joint name="f" '
                    'type="fixed"><parent link="a"/><child link="b"/></joint></robot>')
    assert main(["hands", "import", str(path), "-o", str(tmp_path / "out"), "--no-search"]) == 2
    assert "stick.urdf: joint: no fingers found" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
