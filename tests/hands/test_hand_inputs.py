"""hand.yaml mistakes named by file and field: unknown keys, poses past limits, bad mapping
channels (in `hands check` too), files outside the hand's folder."""

from __future__ import annotations

import pytest
import yaml

from graspsim.assets import data_dir
from graspsim.cli import main
from graspsim.errors import SpecError
from graspsim.hands.loader import parse_spec


@pytest.fixture()
def bh3(tmp_path):
    """A copy of the shipped BH3 spec as a dict, and where to write it."""
    data = yaml.safe_load((data_dir("models") / "bh3" / "hand.yaml").read_text())
    folder = tmp_path / "mybh3"
    folder.mkdir()
    return data, folder / "hand.yaml"


def _write(path, data):
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_the_copy_loads(bh3):
    data, path = bh3
    assert parse_spec(_write(path, data)).name == "bh3"


def test_unknown_top_level_key(bh3):
    data, path = bh3
    data["colour"] = [1, 0, 0, 1]
    with pytest.raises(SpecError, match=r"hand\.yaml: colour: unknown top-level key"):
        parse_spec(_write(path, data))


def test_pose_outside_the_joint_limits(bh3):
    data, path = bh3
    data["poses"]["open"]["index.proximal"] = 400
    with pytest.raises(SpecError, match=r"poses\.open\.index\.proximal: 400 is outside"):
        parse_spec(_write(path, data))


def test_mesh_outside_the_hand_folder(bh3):
    data, path = bh3
    (path.parent.parent / "evil.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    data["palm"]["collision"] = [{"type": "mesh", "filename": "../evil.obj"}]
    with pytest.raises(SpecError, match=r"palm\.collision\[0\]\.filename: .*leaves the hand"):
        parse_spec(_write(path, data))


def test_hands_check_names_an_unknown_glove_channel(bh3, capsys):
    data, path = bh3
    data["mapping"]["joints"]["thumb.distal"] = {"from": "thumb.ipp"}
    code = main(["hands", "check", str(_write(path, data))])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert "mapping.joints.thumb.distal.from" in err and "thumb.ipp" in err
