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
                 "--width", "160", "--height", "120"]) == 0
    assert png.is_file()
    capsys.readouterr()

    import graspsim.sim.render as render

    real = render.render_urdf_on_table
    monkeypatch.setattr(render, "render_urdf_on_table",  # the body's visual does not load
                        lambda urdf, *a, **k: real(None, *a, **k))
    png2 = tmp_path / "empty.png"
    code = main(["objects", "render", str(tmp_path / "cup"), "-o", str(png2),
                 "--width", "160", "--height", "120"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "does not show in the render" in err
    assert "object.yaml" in err and not png2.exists()
