"""`objects render` shows an imported mesh, and refuses to write a picture of the empty table."""

import trimesh

from graspsim.cli import main


def test_imported_mesh_renders_and_an_invisible_one_is_refused(tmp_path, capsys, monkeypatch):
    mesh = tmp_path / "cup.obj"
    trimesh.creation.annulus(r_min=0.03, r_max=0.04, height=0.1, sections=16).export(mesh)
    assert main(["objects", "import", str(mesh), "--name", "cup", "--mass", "0.2",
                 "-o", str(tmp_path / "cup")]) == 0
    png = tmp_path / "cup.png"
    assert main(["objects", "render", str(tmp_path / "cup"), "-o", str(png),
                 "--width", "160", "--height", "160"]) == 0
    assert png.is_file()
    capsys.readouterr()

    import graspsim.sim.render as render

    monkeypatch.setattr(render, "_look_mask_count",  # the body's visual does not load
                        lambda *a, **k: 0)
    png2 = tmp_path / "empty.png"
    code = main(["objects", "render", str(tmp_path / "cup"), "-o", str(png2),
                 "--width", "160", "--height", "160"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "does not show in the render" in err
    assert "cup" in err and not png2.exists()
