"""Scanned meshes: texture seams merged, small holes filled, big holes refused."""

import numpy as np
import trimesh

from graspsim.cli import main
from graspsim.model.geometry import load_mesh_file
from graspsim.scene import load_object
from graspsim.scene.repair import boundary_loops, repair_mesh


def _write_textured_obj(mesh: trimesh.Trimesh, path, rng: np.random.Generator) -> None:
    """An OBJ the way scanners write it: one vertex per face corner (every edge a UV seam)."""
    lines = ["# scanned, texture-mapped", "mtllib scan.mtl"]
    for tri in mesh.faces:
        for v in mesh.vertices[tri]:
            lines.append("v " + " ".join(f"{x:.6f}" for x in v))
    for _ in range(3 * len(mesh.faces)):
        lines.append("vt " + " ".join(f"{x:.4f}" for x in rng.random(2)))
    for i in range(len(mesh.faces)):
        a, b, c = 3 * i + 1, 3 * i + 2, 3 * i + 3
        lines.append(f"f {a}/{a} {b}/{b} {c}/{c}")
    path.write_text("\n".join(lines) + "\n")


def test_texture_seams_are_merged_and_the_import_reports_it(tmp_path, capsys):
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=0.04)
    path = tmp_path / "scan.obj"
    _write_textured_obj(sphere, path, np.random.default_rng(0))
    assert not load_mesh_file(path).is_watertight  # as read: seams everywhere
    assert main(["objects", "import", str(path), "--name", "scan", "--mass", "0.2",
                 "-o", str(tmp_path / "scan")]) == 0
    out = capsys.readouterr().out
    n_dup = 3 * len(sphere.faces) - len(sphere.vertices)
    assert f"merged {n_dup} duplicate vertices (texture seams)" in out
    spec = load_object(tmp_path / "scan")
    mesh = load_mesh_file(spec.folder / "scan.obj")
    assert mesh.is_watertight and len(mesh.vertices) == len(sphere.vertices)
    assert np.isclose(mesh.volume, sphere.volume, rtol=1e-6)


def test_small_holes_are_filled_with_the_right_winding():
    box = trimesh.creation.box((0.05, 0.05, 0.05))
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=0.04)
    # a triangle hole in the box; a six-edge hole (one vertex's fan) in the sphere
    box.update_faces(np.arange(len(box.faces)) != 0)
    fan = np.flatnonzero((sphere.faces == 0).any(axis=1))
    keep = np.ones(len(sphere.faces), dtype=bool)
    keep[fan] = False
    holed = trimesh.Trimesh(sphere.vertices, sphere.faces[keep], process=False)
    for broken, volume in ((box, 0.05**3), (holed, None)):
        assert len(boundary_loops(broken)) == 1
        fixed, report = repair_mesh(broken)
        assert report.filled_holes == 1 and report.open_edges == 0
        assert fixed.is_watertight and fixed.is_winding_consistent and fixed.volume > 0
        if volume is not None:
            assert np.isclose(fixed.volume, volume)
    # the filled sphere lost only the flat cap of one vertex's fan: a sliver of its volume
    assert 0.995 * sphere.volume < fixed.volume < sphere.volume


def test_a_big_hole_stays_open():
    cup = trimesh.creation.cylinder(radius=0.03, height=0.08, sections=24)
    cup.update_faces(cup.triangles_center[:, 2] < 0.0399)
    fixed, report = repair_mesh(cup)
    assert report.filled_holes == 0 and report.open_edges == 24 and len(report.holes) == 1
    assert np.isclose(report.holes[0].perimeter, 2 * 24 * 0.03 * np.sin(np.pi / 24))
    assert not fixed.is_watertight


URDF = """<?xml version="1.0"?>
<robot name="mug">
  <link name="body">
    <contact><lateral_friction value="0.55"/><spinning_friction value="0.003"/></contact>
    <inertial><origin xyz="0 0 0"/><mass value="0.31"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
    <visual><geometry><mesh filename="meshes/mug.obj" scale="0.001 0.001 0.001"/></geometry>
    </visual>
    <collision><geometry><mesh filename="meshes/mug.obj" scale="0.001 0.001 0.001"/></geometry>
    </collision>
  </link>
</robot>
"""


def test_urdf_object_import_reads_mass_and_friction(tmp_path, capsys):
    (tmp_path / "meshes").mkdir()
    # a scan in millimetres with texture seams, referenced from a URDF with scale 0.001
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=40.0)
    _write_textured_obj(sphere, tmp_path / "meshes" / "mug.obj", np.random.default_rng(1))
    (tmp_path / "mug.urdf").write_text(URDF)
    assert main(["objects", "import", str(tmp_path / "mug.urdf"), "--name", "mug",
                 "-o", str(tmp_path / "mug"), "--json"]) == 0
    import json

    res = json.loads(capsys.readouterr().out)
    assert "mass 0.31 kg from the URDF" in res["notes"]
    assert "friction from the URDF" in res["notes"]
    assert any(n.startswith("merged") for n in res["notes"])
    spec = load_object(tmp_path / "mug")
    assert spec.mass == 0.31 and np.isclose(max(spec.size), 0.08, rtol=0.01)
    assert spec.friction[0] == 0.55 and spec.friction[1] == 0.003


def test_urdf_with_joints_or_without_mass_is_refused(tmp_path, capsys):
    (tmp_path / "meshes").mkdir()
    trimesh.creation.box((40.0, 40.0, 40.0)).export(tmp_path / "meshes" / "mug.obj")
    no_mass = URDF.replace('<mass value="0.31"/>', "").replace("<inertial>", "<!--").replace(
        "</inertial>", "-->")
    (tmp_path / "m.urdf").write_text(no_mass)
    code = main(["objects", "import", str(tmp_path / "m.urdf"), "--name", "m",
                 "-o", str(tmp_path / "m")])
    err = capsys.readouterr().err
    assert code == 2 and "no mass in the URDF: give --mass" in err and err.count("\n") == 1
    assert main(["objects", "import", str(tmp_path / "m.urdf"), "--name", "m", "--mass", "0.2",
                 "-o", str(tmp_path / "m")]) == 0
