import os
from pathlib import Path

import pytest

from graspsim import assets
from graspsim.errors import UnknownNameError


def test_data_dirs_found_from_checkout():
    for kind in assets.DATA_KINDS:
        assert assets.data_dir(kind).is_dir(), kind


def test_unknown_kind_lists_known():
    with pytest.raises(UnknownNameError, match="models"):
        assets.data_dir("nope")


def test_resolve_unknown_name_lists_known(tmp_path, monkeypatch):
    monkeypatch.setenv("GRASPSIM_DATA", str(tmp_path))
    (tmp_path / "models" / "a").mkdir(parents=True)
    (tmp_path / "models" / "a" / "hand.yaml").write_text("name: a\n")
    assert assets.resolve("models", "a", "hand.yaml").name == "hand.yaml"
    with pytest.raises(UnknownNameError, match="known: a"):
        assets.resolve("models", "zzz", "hand.yaml")


def _entry(root, kind, name, marker, text="name: x\n"):
    folder = root / kind / name
    folder.mkdir(parents=True)
    (folder / marker).write_text(text)
    return folder / marker


def test_search_path_order_graspsim_path_then_cwd_then_shipped(tmp_path, monkeypatch):
    first, second, cwd = tmp_path / "first", tmp_path / "second", tmp_path / "work"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    monkeypatch.setenv("GRASPSIM_PATH", f"{first}{os.pathsep}{second}")
    in_second = _entry(second, "objects", "can_66", "object.yaml")  # shadows the shipped one
    in_first = _entry(first, "objects", "mine", "object.yaml")
    _entry(second, "objects", "mine", "object.yaml")
    in_cwd = _entry(cwd, "objects", "local", "object.yaml")
    assert assets.resolve("objects", "mine", "object.yaml") == in_first
    assert assets.resolve("objects", "can_66", "object.yaml") == in_second
    assert assets.resolve("objects", "local", "object.yaml") == in_cwd
    shipped = assets.resolve("objects", "box_70", "object.yaml")
    assert shipped.parent.parent == assets.data_dir("objects")
    names = assets.list_names("objects", "object.yaml")
    assert {"mine", "local", "can_66", "box_70"} <= set(names)
    origins = [o for o, _ in assets.search_path("objects")]
    assert origins == ["GRASPSIM_PATH", "GRASPSIM_PATH", "./", "shipped"]


def test_paths_command_names_where_each_kind_is_found(tmp_path, monkeypatch, capsys):
    import json

    from graspsim.cli import main

    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("GRASPSIM_PATH", raising=False)
    _entry(tmp_path, "models", "myhand", "hand.yaml")
    assert main(["paths", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"models", "objects", "classifiers"}
    local, shipped = out["models"]
    assert local["origin"] == "./" and local["names"] == ["myhand"]
    assert shipped["origin"] == "shipped" and "bh3" in shipped["names"]
    assert out["objects"][0]["exists"] is False


def test_objects_import_writes_to_the_users_folder(tmp_path, monkeypatch, capsys):
    import trimesh

    from graspsim.cli import main
    from graspsim.scene import load_object

    monkeypatch.chdir(tmp_path)
    mesh = tmp_path / "bead.stl"
    trimesh.creation.icosphere(2, radius=0.015).export(mesh)
    before = sorted(p.name for p in assets.data_dir("objects").iterdir())
    assert main(["objects", "import", str(mesh), "--name", "bead", "--mass", "0.01"]) == 0
    assert (tmp_path / "objects" / "bead" / "object.yaml").is_file()
    assert sorted(p.name for p in assets.data_dir("objects").iterdir()) == before
    assert load_object("bead").source == (tmp_path / "objects" / "bead" / "object.yaml")
    assert main(["objects", "import", str(mesh), "--name", "bead", "--mass", "0.01"]) == 2
    assert "--force" in capsys.readouterr().err


def test_a_stray_file_never_shadows_a_shipped_name(tmp_path, monkeypatch):
    from graspsim.assets import data_dir, resolve

    monkeypatch.chdir(tmp_path)
    (tmp_path / "can_66").write_text("not an object\n")
    assert resolve("objects", "can_66", "object.yaml") == (
        data_dir("objects") / "can_66" / "object.yaml")
    # a folder of the right kind is used as given, and a path with a separator is a path
    mine = tmp_path / "objs" / "can_66"
    mine.mkdir(parents=True)
    (mine / "object.yaml").write_text("x: 1\n")
    assert resolve("objects", "objs/can_66", "object.yaml").resolve() == mine / "object.yaml"
    (tmp_path / "objs" / "thing.yaml").write_text("x: 1\n")
    got = resolve("objects", "objs/thing.yaml", "object.yaml")
    assert got.resolve() == tmp_path / "objs" / "thing.yaml"


def test_a_bare_name_that_could_mean_two_things_says_which_was_used(tmp_path, monkeypatch,
                                                                     capsys):
    from graspsim import assets
    from graspsim.assets import data_dir, resolve

    monkeypatch.setattr(assets, "_NOTED", set())
    monkeypatch.chdir(tmp_path)
    (tmp_path / "can_66").write_text("not an object\n")
    assert resolve("objects", "can_66", "object.yaml") == (
        data_dir("objects") / "can_66" / "object.yaml")
    err = capsys.readouterr().err
    assert err == ("note: using shipped object 'can_66' (a file ./can_66 exists; pass ./can_66 "
                   "to use it)\n")
    resolve("objects", "can_66", "object.yaml")
    assert capsys.readouterr().err == ""  # once per process
    assert resolve("objects", "./can_66", "object.yaml") == Path("./can_66")
    assert capsys.readouterr().err == ""
    # a folder of the right kind in the working directory wins, and says so
    (tmp_path / "default").mkdir()
    (tmp_path / "default" / "manifest.json").write_text("{}\n")
    assert resolve("classifiers", "default", "manifest.json") == Path("default/manifest.json")
    assert capsys.readouterr().err == ("note: using ./default (a folder with manifest.json), "
                                       "not the shipped classifier 'default'\n")
    # no note when nothing else has the name
    resolve("objects", "ball_80", "object.yaml")
    assert capsys.readouterr().err == ""
