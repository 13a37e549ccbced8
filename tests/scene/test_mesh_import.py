"""`graspsim objects import`: checks, decomposition of concave meshes, the written folder."""

import json

import numpy as np
import pytest
import trimesh

from graspsim.cli import main
from graspsim.scene import load_object
from graspsim.scene.importer import check_mesh
from graspsim.sim.bullet import connect_direct
from graspsim.sim.bullet import pybullet as p
from graspsim.sim.decompose import convex_decomposition


def run_cli(capsys, *argv):
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse's own refusals (exit 2), as a user sees them
        code = exc.code
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.fixture()
def ring(tmp_path):
    path = tmp_path / "ring.obj"
    trimesh.creation.annulus(r_min=0.02, r_max=0.04, height=0.02, sections=6).export(path)
    return path


def test_concave_mesh_is_decomposed_and_keeps_its_hole(ring, tmp_path, capsys):
    out = tmp_path / "objs" / "ring"
    code, stdout, err = run_cli(capsys, "objects", "import", ring, "--name", "ring", "--mass",
                                0.1, "-o", out, "--grasp-type", "power", "--json")
    assert code == 0, err
    info = json.loads(stdout)  # JSON only on stdout
    assert info["name"] == "ring" and info["grasp_types"] == ["power"]
    assert any("decomposed into" in n for n in info["notes"])
    obj = load_object(out)
    assert len(obj.collision) >= 4 and obj.shape_type == "mesh"
    assert np.isclose(obj.mass, 0.1) and np.allclose(obj.size, (0.08, 0.04 * np.sqrt(3), 0.02))
    assert (out / "object.urdf").is_file() and (out / "collision" / "part_00.obj").is_file()
    client = connect_direct()
    try:
        body = p.loadURDF(str(obj.urdf_path), obj.rest_pose[0], obj.rest_pose[1],
                          physicsClientId=client)
        assert p.getNumJoints(body, physicsClientId=client) == 0
        z = obj.rest_pose[0][2]
        down = p.rayTest([0, 0, 0.2], [0, 0, -0.1], physicsClientId=client)[0]
        assert down[0] < 0  # the hole is not filled by the convex parts
        side = p.rayTest([0.03, 0, 0.2], [0.03, 0, -0.1], physicsClientId=client)[0]
        assert side[0] == body and abs(side[3][2] - (z + 0.01)) < 0.003
    finally:
        p.disconnect(client)


def test_convex_mesh_is_not_decomposed(tmp_path, capsys):
    path = tmp_path / "pebble.stl"
    trimesh.creation.icosphere(2, radius=0.02).export(path)
    code, stdout, err = run_cli(capsys, "objects", "import", path, "--name", "pebble", "--mass",
                                0.05, "-o", tmp_path / "pebble")
    assert code == 0, err
    obj = load_object(tmp_path / "pebble")
    assert len(obj.collision) == 1 and obj.collision[0].filename == "pebble.obj"
    assert not (tmp_path / "pebble" / "collision").exists()


def test_millimetre_mesh_needs_scale(tmp_path, capsys):
    path = tmp_path / "brick.ply"
    trimesh.creation.box((50, 30, 20)).export(path)
    code, _, err = run_cli(capsys, "objects", "import", path, "--name", "brick", "--mass", 0.2,
                           "-o", tmp_path / "brick")
    assert code == 2 and err.count("\n") == 1 and "--scale 0.001" in err and "brick.ply" in err
    code, _, err = run_cli(capsys, "objects", "import", path, "--name", "brick", "--mass", 0.2,
                           "-o", tmp_path / "brick", "--scale", 0.001)
    assert code == 0, err
    assert np.allclose(load_object(tmp_path / "brick").size, (0.05, 0.03, 0.02))


def test_mesh_with_a_hole_is_rejected(tmp_path, capsys):
    # an open cup: a cylinder without its top cap (a hole as wide as the mesh, never guessed)
    cup = trimesh.creation.cylinder(radius=0.03, height=0.08, sections=24)
    top = cup.triangles_center[:, 2] > 0.0399
    cup.update_faces(~top)
    path = tmp_path / "open.obj"
    cup.export(path)
    code, out, err = run_cli(capsys, "objects", "import", path, "--name", "open", "--mass", 0.1,
                             "-o", tmp_path / "open")
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "not watertight after repair (24 open edges in 1 hole(s)" in err and "open.obj" in err
    assert "MeshLab" in err
    assert not (tmp_path / "open").exists()


def test_degenerate_faces_are_removed(tmp_path):
    box = trimesh.creation.box((0.05, 0.05, 0.05))
    faces = np.vstack([box.faces, [[0, 0, 1], [2, 2, 2]]])
    path = tmp_path / "dirty.obj"
    path.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in box.vertices)
                    + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces))
    checked = check_mesh(path)
    assert checked.convex and len(checked.mesh.faces) == 12
    assert any("degenerate" in n for n in checked.notes)


@pytest.mark.parametrize(
    ("content", "suffix", "message"),
    [("this is not a mesh\n", ".obj", "cannot read mesh|no triangles"),
     ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", ".txt", "unsupported mesh format"),
     ("v 0 0 0\nv 0.01 0 0\nv 0.02 0 0\nf 1 2 3\n", ".obj", "degenerate|no triangles")],
)
def test_broken_mesh_files(tmp_path, capsys, content, suffix, message):
    path = tmp_path / f"broken{suffix}"
    path.write_text(content)
    code, _, err = run_cli(capsys, "objects", "import", path, "--name", "broken", "--mass", 0.1,
                           "-o", tmp_path / "broken")
    assert code == 2 and err.count("\n") == 1
    assert any(m in err for m in message.split("|")), err


def test_bad_arguments(ring, tmp_path, capsys):
    code, _, err = run_cli(capsys, "objects", "import", ring, "--name", "Ring!", "--mass", 0.1)
    assert code == 2 and "--name" in err
    code, _, err = run_cli(capsys, "objects", "import", ring, "--name", "r", "--mass", -1)
    assert code == 2 and "--mass" in err
    code, _, err = run_cli(capsys, "objects", "import", tmp_path / "nope.obj", "--name", "r",
                           "--mass", 1)
    assert code == 2 and "no such file" in err


def test_existing_folder_needs_force(ring, tmp_path, capsys):
    out = tmp_path / "ring"
    first = run_cli(capsys, "objects", "import", ring, "--name", "ring", "--mass", 0.1, "-o", out)
    assert first[0] == 0
    code, _, err = run_cli(capsys, "objects", "import", ring, "--name", "ring", "--mass", 0.1,
                           "-o", out)
    assert code == 2 and "--force" in err
    code, _, _ = run_cli(capsys, "objects", "import", ring, "--name", "ring", "--mass", 0.2,
                         "-o", out, "--force")
    assert code == 0 and np.isclose(load_object(out).mass, 0.2)


def test_decomposition_is_deterministic():
    ring = trimesh.creation.annulus(r_min=0.02, r_max=0.04, height=0.02, sections=6)
    first = convex_decomposition(ring.vertices, ring.faces, resolution=20_000)
    second = convex_decomposition(ring.vertices, ring.faces, resolution=20_000)
    assert len(first) == len(second) >= 3
    for (va, fa), (vb, fb) in zip(first, second, strict=True):
        assert np.array_equal(va, vb) and np.array_equal(fa, fb)
