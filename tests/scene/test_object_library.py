"""Contract tests over every shipped object folder in objects/."""

import numpy as np
import pytest

from graspsim.assets import data_dir
from graspsim.scene import list_objects, load_object
from graspsim.scene.shipped import SHIPPED_MESHES
from graspsim.scene.urdf import object_urdf_text
from graspsim.types import GRASP_TYPES

SHIPPED = ("handle_bar", "bag_handle", "ball_80", "box_70", "bottle_60", "can_66", "card",
           "key_plate", "pen_cap", "sphere_25")
FOLDERS = sorted(p.name for p in data_dir("objects").iterdir() if p.is_dir())


def test_shipped_names_match_the_contract():
    assert set(SHIPPED) <= set(list_objects())
    covered = {g for n in list_objects() for g in load_object(n, write_urdf=False).grasp_types}
    assert covered == set(GRASP_TYPES)
    for g in GRASP_TYPES:  # at least two objects per grasp type
        assert sum(g in load_object(n, write_urdf=False).grasp_types for n in SHIPPED) >= 2


def test_at_least_two_mesh_objects():
    meshes = [n for n in list_objects() if load_object(n, write_urdf=False).shape_type == "mesh"]
    assert len(meshes) >= 2


@pytest.mark.parametrize("name", FOLDERS)
def test_object_contract(name):
    folder = data_dir("objects") / name
    committed = (folder / "object.urdf").read_bytes()  # read before loading can rewrite it
    obj = load_object(name, write_urdf=False)
    assert obj.name == name and obj.source == (folder / "object.yaml").resolve()
    assert obj.mass > 0 and obj.max_radius > 0
    assert np.all(np.linalg.eigvalsh(obj.inertia) > 0)
    assert np.allclose(obj.inertia, obj.inertia.T)
    assert object_urdf_text(obj).encode() == committed
    mesh = obj.trimesh()
    assert mesh.is_watertight
    assert np.allclose(mesh.center_mass, obj.com, atol=1e-9)
    assert np.allclose(mesh.extents, obj.size)
    assert set(obj.grasp_types) <= set(GRASP_TYPES) and obj.grasp_types
    xyz, quat = obj.rest_pose
    assert xyz[2] > 0 and np.isclose(np.linalg.norm(quat), 1.0)
    assert 0.005 < max(obj.size) < 0.3


def test_realistic_sizes():
    size = {n: load_object(n, write_urdf=False).size for n in SHIPPED}
    assert np.allclose(size["ball_80"], 0.08)
    assert np.allclose(size["box_70"], 0.07)
    assert np.allclose(size["bottle_60"], (0.06, 0.06, 0.2))
    assert np.allclose(size["can_66"], (0.066, 0.066, 0.12))
    assert np.isclose(size["pen_cap"][0], 0.015) and np.isclose(size["sphere_25"][0], 0.025)


def test_inertia_of_a_primitive_matches_the_formula():
    ball = load_object("ball_80", write_urdf=False)
    assert np.allclose(ball.inertia, np.eye(3) * 0.4 * 0.15 * 0.04**2, rtol=0.01)
    can = load_object("can_66", write_urdf=False)
    r, h, m = 0.033, 0.12, 0.25
    assert np.isclose(can.inertia[2, 2], 0.5 * m * r**2, rtol=0.01)
    assert np.isclose(can.inertia[0, 0], m * (3 * r**2 + h**2) / 12, rtol=0.01)


@pytest.mark.parametrize("name", sorted(SHIPPED_MESHES))
def test_shipped_mesh_files_are_reproducible(name, tmp_path):
    from graspsim.model.geometry import write_obj

    recipe = SHIPPED_MESHES[name]
    # the stored mesh is the generated one, written through the import path (same bytes)
    write_obj(recipe["build"](), tmp_path / "raw.obj")
    from graspsim.scene.importer import check_mesh

    checked = check_mesh(tmp_path / "raw.obj")
    write_obj(checked.mesh, tmp_path / f"{name}.obj",
              comment=f"{name}, metres, from {name}.obj")
    stored = data_dir("objects") / name / f"{name}.obj"
    assert (tmp_path / f"{name}.obj").read_bytes() == stored.read_bytes()
