"""Issue 22: `objects import` said nothing about NaN vertices, shadowed shipped objects and
refused a URDF's non-uniform mesh scale with numpy reprs."""

import numpy as np
import pytest
import trimesh

from graspsim.cli import main
from graspsim.scene import load_object


def _box_lines(corner: str | None = None) -> str:
    box = trimesh.creation.box((0.05, 0.05, 0.05))
    lines = [f"v {x:g} {y:g} {z:g}" for x, y, z in box.vertices]
    if corner is not None:
        lines[3] = f"v {corner} 0.025 0.025"
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in box.faces]
    return "\n".join(lines) + "\n"


def _import(capsys, *argv) -> tuple[int, str, str]:
    code = main(["objects", "import", *map(str, argv)])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_a_non_finite_vertex_is_refused_naming_file_and_vertex(value, tmp_path, capsys):
    mesh = tmp_path / "bad.obj"
    mesh.write_text(_box_lines(value))
    code, _, err = _import(capsys, mesh, "--name", "bad", "--mass", 0.1, "-o", tmp_path / "o")
    assert code == 2 and err.count("\n") == 1, err
    assert str(mesh) in err and "vertex 4 of 8" in err and value.lstrip("-") in err
    assert "filled" not in err and not (tmp_path / "o").exists()


def test_an_import_named_like_a_shipped_object_is_refused_unless_forced(tmp_path, capsys,
                                                                        monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "box.obj").write_text(_box_lines())
    code, _, err = _import(capsys, "box.obj", "--name", "can_66", "--mass", 0.1)
    assert code == 2 and err.count("\n") == 1
    assert "'can_66' is a shipped object" in err and "--name" in err and "--force" in err
    assert not (tmp_path / "objects").exists()
    assert load_object("can_66").shape_type == "cylinder"  # the shipped one is still found
    code, _, err = _import(capsys, "box.obj", "--name", "can_66", "--mass", 0.1, "--force")
    assert code == 0, err
    assert (tmp_path / "objects" / "can_66" / "object.yaml").is_file()


URDF = """<robot name="thing">
  <link name="base">
    <inertial><mass value="0.2"/>
      <inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><mesh filename="box.obj" scale="1 0.95 2"/></geometry></collision>
  </link>
</robot>
"""


def test_a_urdf_with_a_non_uniform_mesh_scale_is_imported_scaled(tmp_path, capsys):
    (tmp_path / "box.obj").write_text(_box_lines())
    (tmp_path / "thing.urdf").write_text(URDF)
    code, out, err = _import(capsys, tmp_path / "thing.urdf", "--name", "thing",
                             "-o", tmp_path / "thing")
    assert code == 0, err
    assert "scaled 1 x 0.95 x 2" in out and "np.float64" not in out + err
    spec = load_object(tmp_path / "thing")
    assert np.allclose(sorted(spec.size), sorted([0.05, 0.0475, 0.1]), atol=1e-6)


def test_a_bad_scale_is_said_without_numpy_reprs(tmp_path):
    from graspsim.errors import SpecError
    from graspsim.scene.importer import check_mesh

    (tmp_path / "box.obj").write_text(_box_lines())
    with pytest.raises(SpecError) as exc:
        check_mesh(tmp_path / "box.obj", np.array([1.0, 0.0, 1.0]))
    assert "got 1 x 0 x 1" in str(exc.value) and "np.float64" not in str(exc.value)
