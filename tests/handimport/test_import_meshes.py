"""Mesh paths of imported URDFs: package:// and relative paths, missing meshes, --collision."""

from __future__ import annotations

import shutil

import pytest

from graspsim.errors import SpecError
from graspsim.handimport.meshes import (
    fitted_primitive,
    prepare_shapes,
    resolve_mesh,
    resolve_meshes,
)
from graspsim.model.urdf import read_urdf


def test_package_paths_resolve_from_the_package_folder(fixture_urdfs):
    urdf = fixture_urdfs["quad4"]  # quad4/urdf/quad4.urdf, meshes in quad4/meshes
    model = resolve_meshes(read_urdf(urdf))
    shape = model.links["link_1"].collisions[0].geometry
    assert shape.filename == "package://quad4/meshes/link_1.stl"
    assert shape.mesh_path == (urdf.parent.parent / "meshes" / "link_1.stl").resolve()


def test_relative_and_package_paths(tmp_path):
    (tmp_path / "pkg" / "meshes").mkdir(parents=True)
    mesh = tmp_path / "pkg" / "meshes" / "a.stl"
    mesh.write_text("solid a\nendsolid a\n")
    urdf = tmp_path / "pkg" / "robot.urdf"
    assert resolve_mesh(urdf, "meshes/a.stl", "x") == mesh.resolve()
    assert resolve_mesh(urdf, "package://pkg/meshes/a.stl", "x") == mesh.resolve()
    assert resolve_mesh(urdf, f"file://{mesh}", "x") == mesh.resolve()


def test_a_missing_mesh_names_the_urdf_and_the_link(fixture_urdfs, tmp_path):
    source = fixture_urdfs["quad4"].parent.parent
    copy = tmp_path / "quad4"
    shutil.copytree(source, copy)
    (copy / "meshes" / "link_6.stl").unlink()
    urdf = copy / "urdf" / "quad4.urdf"
    with pytest.raises(SpecError) as err:
        resolve_meshes(read_urdf(urdf))
    assert err.value.source == str(urdf)
    assert err.value.field == "link link_6 collision[0]"
    assert "package://quad4/meshes/link_6.stl" in str(err.value)


def test_collision_meshes_kept_or_replaced(fixture_urdfs, tmp_path):
    model = resolve_meshes(read_urdf(fixture_urdfs["quad4"]))
    kept, counts = prepare_shapes(model, "mesh", tmp_path / "kept")
    assert counts["collision_meshes"] == 15 and counts["meshes_copied"] == 15
    g = kept.links["link_2"].collisions[0].geometry
    assert g.filename == "meshes/link_2.stl" and g.mesh_path.is_file()
    fitted, counts = prepare_shapes(model, "primitives", tmp_path / "prim")
    assert counts["primitives_fitted"] == 15 and counts["meshes_copied"] == 0
    capsule = fitted.links["link_2"].collisions[0].geometry
    assert capsule.type == "capsule"
    # the fixture's mesh is a 9.5 mm capsule, 35 mm joint to joint
    assert capsule.radius == pytest.approx(0.0095, abs=5e-4)
    assert capsule.length + 2 * capsule.radius == pytest.approx(0.035, abs=1e-3)


def test_a_squat_mesh_becomes_a_box(tmp_path):
    import trimesh

    from graspsim.model.geometry import Geometry

    path = tmp_path / "cube.stl"
    trimesh.creation.box(extents=[0.02, 0.03, 0.025]).export(path)
    box = fitted_primitive(Geometry("mesh", filename="cube.stl", mesh_path=path), "w", path)
    assert box.type == "box"
    assert sorted(box.size) == pytest.approx([0.02, 0.025, 0.03], abs=1e-6)
