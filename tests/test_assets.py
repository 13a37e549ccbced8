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
