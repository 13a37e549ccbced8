"""Malformed hand specs raise SpecError naming file and field; the CLI exits 2 with one line."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml

from graspsim.assets import data_dir
from graspsim.cli import main
from graspsim.errors import SpecError
from graspsim.hands import load_hand


def _bh3_copy(tmp_path: Path) -> tuple[Path, dict]:
    folder = tmp_path / "myhand"
    folder.mkdir()
    src = data_dir("models") / "bh3" / "hand.yaml"
    data = yaml.safe_load(src.read_text())
    return folder / "hand.yaml", data


def _write(path: Path, data: dict) -> Path:
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _j(data, finger=1, joint=1):
    return data["fingers"][finger]["joints"][joint]


CASES = {
    "missing field": (lambda d: _j(d).pop("axis"), "fingers[1].joints[1].axis"),
    "unknown parent": (lambda d: _j(d).__setitem__("parent", "nowhere"),
                       "fingers[1].joints[1].parent"),
    "unknown coupled joint": (lambda d: _j(d).__setitem__("follows", "index.nothing"),
                              "fingers[1].joints[1].follows"),
    "lo > hi": (lambda d: _j(d).__setitem__("limits", [50, 10]), "fingers[1].joints[1].limits"),
    "negative mass": (lambda d: _j(d)["link"].__setitem__("mass", -0.1),
                      "fingers[1].joints[1].link.mass"),
    "missing mesh": (lambda d: _j(d)["link"].__setitem__(
        "collision", [{"type": "mesh", "filename": "nope.stl"}]),
                     "fingers[1].joints[1].link.collision[0].filename"),
    "no grasp type": (lambda d: d.__setitem__("grasps", {}), "grasps"),
    "grasp type without closed": (lambda d: d["grasps"]["chuck"].pop("closed"),
                                  "grasps.chuck.closed"),
    "unknown joint in pose": (lambda d: d["poses"]["open"].__setitem__("index.bogus", 3),
                              "poses.open.index.bogus"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_malformed_spec_names_file_and_field(tmp_path, case, capsys):
    path, data = _bh3_copy(tmp_path)
    mutate, field = CASES[case]
    mutate(data)
    _write(path, data)
    with pytest.raises(SpecError) as info:
        load_hand(path)
    assert info.value.field == field
    assert str(path) in str(info.value)
    assert main(["hands", "check", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and field in err[0] and "Traceback" not in err[0]


def test_yaml_syntax_error_gives_line(tmp_path, capsys):
    path = tmp_path / "hand.yaml"
    path.write_text("name: broken\npalm: [1, 2\nfingers: []\n")
    with pytest.raises(SpecError) as info:
        load_hand(path)
    assert "line" in info.value.field and "YAML syntax error" in str(info.value)
    assert main(["hands", "build", str(path)]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_unknown_hand_name_exits_2(capsys):
    assert main(["hands", "check", "no_such_hand"]) == 2
    assert "bh3" in capsys.readouterr().err


def test_degrees_and_radians_agree(tmp_path):
    path, data = _bh3_copy(tmp_path)
    _write(path, data)
    deg = load_hand(path)
    scale = 3.141592653589793 / 180
    for f in data["fingers"]:
        for j in f["joints"]:
            j["limits"] = [v * scale for v in j["limits"]]
            if "rpy" in j.get("origin", {}):
                j["origin"]["rpy"] = [v * scale for v in j["origin"]["rpy"]]
    for section in (data["poses"], *[g for g in data["grasps"].values()]):
        for name, posture in section.items():
            if name == "approach":  # per-grasp approach data: lengths, not angles
                continue
            for k in posture:
                posture[k] *= scale
    data["units"] = "rad"
    rad_path = tmp_path / "rad" / "hand.yaml"
    rad_path.parent.mkdir()
    rad = load_hand(_write(rad_path, data))
    assert rad.lower == pytest.approx(deg.lower) and rad.upper == pytest.approx(deg.upper)
    assert rad.grasps["power"].closed == pytest.approx(deg.grasps["power"].closed)


def test_build_is_deterministic_and_copies_to_output(tmp_path):
    out1, out2 = tmp_path / "a", tmp_path / "b"
    assert main(["hands", "build", "sah", "-o", str(out1)]) == 0
    assert main(["hands", "build", "sah", "-o", str(out2)]) == 0
    assert (out1 / "hand.urdf").read_bytes() == (out2 / "hand.urdf").read_bytes()
    shipped = data_dir("models") / "sah" / "hand.urdf"
    assert (out1 / "hand.urdf").read_bytes() == shipped.read_bytes()


def test_human_variant_build(tmp_path):
    out = tmp_path / "human_s"
    assert main(["hands", "build", "human", "--hand-length", "0.175", "-o", str(out)]) == 0
    small, default = load_hand(out), load_hand("human")
    assert small.name == "human_s" and small.human_length == pytest.approx(0.175)
    assert len(small.independent_joints) == 22
    ratio = small.joint("index.pip").origin_xyz[2] / default.joint("index.pip").origin_xyz[2]
    assert ratio == pytest.approx(0.175 / default.human_length, rel=1e-4)
    text = (out / "hand.yaml").read_text()
    assert main(["hands", "build", "human", "--hand-length", "0.175", "-o", str(out)]) == 0
    assert (out / "hand.yaml").read_text() == text


def test_mesh_link_inertia_from_trimesh(tmp_path):
    import trimesh

    path, data = _bh3_copy(tmp_path)
    trimesh.creation.box(extents=[0.02, 0.02, 0.04]).export(path.parent / "block.stl")
    link = _j(data)["link"]
    link["collision"] = [{"type": "mesh", "filename": "block.stl"}]
    link.pop("mass")
    link["density"] = 1000.0
    hand = load_hand(_write(path, data))
    spec = hand.links[link["name"]]
    assert spec.mass == pytest.approx(0.016, rel=1e-6)
    assert spec.inertia[2, 2] == pytest.approx(0.016 * (0.02**2 + 0.02**2) / 12, rel=1e-6)
    assert "block.stl" in hand.urdf_path.read_text()


def test_stale_urdf_is_rewritten(tmp_path):
    folder = tmp_path / "bh3copy"
    shutil.copytree(data_dir("models") / "bh3", folder)
    (folder / "hand.urdf").write_text("stale")
    hand = load_hand(folder)
    assert hand.urdf_path.read_text().startswith("<?xml")


def test_a_hand_may_define_only_some_grasp_types(tmp_path):
    """A gripper without a hook grip loads; asking it for a hook names what it has."""
    from graspsim.errors import UnknownNameError
    from graspsim.sim.planner import default_postures

    path, data = _bh3_copy(tmp_path)
    data["grasps"].pop("hook")
    _write(path, data)
    hand = load_hand(path)
    assert "hook" not in hand.grasps and "power" in hand.grasps
    with pytest.raises(UnknownNameError, match="grasp type of hand"):
        default_postures(hand, "hook")
