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
