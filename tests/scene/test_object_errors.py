"""Malformed object files and broken meshes give one-line errors (exit 2) through the CLI."""

import textwrap

import numpy as np
import pytest
import trimesh

from graspsim.cli import main
from graspsim.errors import SpecError
from graspsim.scene.spec import parse_object

GOOD = """\
shape: {type: box, size: [0.05, 0.04, 0.03]}
mass: 0.1
friction: {lateral: 0.8}
grasp_types: [power]
"""


def write(tmp_path, text, name="thing"):
    folder = tmp_path / name
    folder.mkdir(exist_ok=True)
    (folder / "object.yaml").write_text(textwrap.dedent(text))
    return folder / "object.yaml"


def run_cli(capsys, *argv):
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_good_file_loads_and_writes_its_urdf(tmp_path):
    path = write(tmp_path, GOOD)
    from graspsim.scene import load_object

    obj = load_object(path)
    assert obj.name == "thing" and np.isclose(obj.mass, 0.1)
    assert obj.urdf_path.is_file() and obj.friction == (0.8, 0.0, 0.0)
    assert np.allclose(obj.rest_pose[0], (0, 0, 0.015))


def test_rest_pose_on_its_side(tmp_path):
    text = GOOD + "rest: {rpy: [1.5707963267948966, 0, 0], xy: [0.1, 0.0]}\n"
    obj = parse_object(write(tmp_path, text))
    assert np.allclose(obj.rest_pose[0], (0.1, 0, 0.02))  # the 0.04 side is now vertical


def test_density_gives_mass(tmp_path):
    text = GOOD.replace("mass: 0.1", "density: 1000")
    obj = parse_object(write(tmp_path, text))
    assert np.isclose(obj.mass, 1000 * 0.05 * 0.04 * 0.03)


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda t: t.replace("mass: 0.1\n", ""), "mass"),
        (lambda t: t.replace("mass: 0.1", "mass: -0.1"), "mass"),
        (lambda t: t.replace("mass: 0.1", "mass: 0.1\ndensity: 500"), "mass"),
        (lambda t: t.replace("[power]", "[power, grab]"), "grasp_types[1]"),
        (lambda t: t.replace("grasp_types: [power]\n", ""), "grasp_types"),
        (lambda t: t.replace("{lateral: 0.8}", "{lateral: -1}"), "friction.lateral"),
        (lambda t: t.replace("{lateral: 0.8}", "{spinning: 0.1}"), "friction.lateral"),
        (lambda t: t.replace("box, size", "boxx, size"), "shape.type"),
        (lambda t: t.replace("[0.05, 0.04, 0.03]", "[0.05, 0.04]"), "shape.size"),
        (lambda t: t.replace("[0.05, 0.04, 0.03]", "[0.05, 0, 0.03]"), "shape.size"),
        (lambda t: t + "colour: [1, 0, 0, 1]\n", "colour"),
        (lambda t: t + "rest: {z: 0.1}\n", "rest.z"),
        (lambda t: t.replace("shape: {type: box, size: [0.05, 0.04, 0.03]}",
                             "shape: {type: mesh, file: missing.obj}"), "shape.file"),
    ],
)
def test_malformed_object_is_one_line_error(tmp_path, capsys, edit, field):
    path = write(tmp_path, edit(GOOD))
    with pytest.raises(SpecError) as info:
        parse_object(path)
    assert info.value.field == field
    code, out, err = run_cli(capsys, "objects", "show", str(path))
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and str(path) in err and field in err


def test_yaml_error_names_the_line(tmp_path, capsys):
    path = write(tmp_path, GOOD.replace("mass: 0.1", "mass: [0.1"))
    code, _, err = run_cli(capsys, "objects", "show", str(path))
    assert code == 2 and err.count("\n") == 1
    assert ": line " in err
    assert "YAML syntax error" in err and str(path) in err


def test_unknown_object_name(capsys):
    code, _, err = run_cli(capsys, "objects", "show", "no_such_object")
    assert code == 2 and "unknown object 'no_such_object'" in err and "can_66" in err


def test_concave_mesh_without_parts_is_rejected(tmp_path):
    folder = tmp_path / "ell"
    folder.mkdir()
    ring = trimesh.creation.annulus(r_min=0.02, r_max=0.04, height=0.02, sections=6)
    ring.export(folder / "ell.obj")
    path = write(tmp_path, GOOD.replace("{type: box, size: [0.05, 0.04, 0.03]}",
                                        "{type: mesh, file: ell.obj}"), name="ell")
    with pytest.raises(SpecError, match="concave") as info:
        parse_object(path)
    assert info.value.field == "shape.collision"


def test_referenced_urdf(tmp_path):
    folder = tmp_path / "ref"
    folder.mkdir()
    (folder / "thing.urdf").write_text(textwrap.dedent("""\
        <robot name="thing"><link name="base">
          <inertial><origin xyz="0 0 0.01"/><mass value="0.2"/>
            <inertia ixx="1e-4" ixy="0" ixz="0" iyy="2e-4" iyz="0" izz="3e-4"/></inertial>
          <collision><origin xyz="0 0 0.01"/><geometry><box size="0.04 0.04 0.02"/></geometry>
          </collision></link></robot>"""))
    text = GOOD.replace("{type: box, size: [0.05, 0.04, 0.03]}", "{type: urdf, file: thing.urdf}")
    obj = parse_object(write(tmp_path, text.replace("mass: 0.1\n", ""), name="ref"))
    assert obj.urdf_path == (folder / "thing.urdf").resolve() and not obj.generated_urdf
    assert np.isclose(obj.mass, 0.2) and np.allclose(obj.com, (0, 0, 0.01))
    assert np.allclose(np.diag(obj.inertia), (1e-4, 2e-4, 3e-4))
    assert np.allclose(obj.rest_pose[0], (0, 0, 0.0)) and np.allclose(obj.size, (0.04, 0.04, 0.02))
    with pytest.raises(SpecError, match="carries its own"):
        parse_object(write(tmp_path, text, name="ref"))
