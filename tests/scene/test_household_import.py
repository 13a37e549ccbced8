"""A generated household set imports with `graspsim objects import` and loads, object by object."""

import contextlib
import io
import json

import numpy as np
import pytest

from graspsim.cli import main
from graspsim.scene import load_object
from graspsim.scene.household import KINDS, household_set
from graspsim.scene.household_files import PACKAGINGS, import_argv, write_household_set


def _import(entry, files, objects):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(import_argv(entry, files, objects, decompose="none"))
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def imported(tmp_path_factory):
    """One object of every kind, the packagings cycled, each imported."""
    root = tmp_path_factory.mktemp("household")
    rng = np.random.default_rng(2026)
    manifest = write_household_set(root / "files", household_set(rng, len(KINDS)), rng)
    results = {e["name"]: (e, *_import(e, root / "files", root / "objects"))
               for e in manifest["objects"]}
    return root, results


def test_the_set_uses_every_packaging(imported):
    _, results = imported
    assert {e["packaging"] for e, *_ in results.values()} == set(PACKAGINGS)


@pytest.mark.parametrize("index", range(len(KINDS)))
def test_every_object_imports_and_loads_as_written(imported, index):
    root, results = imported
    entry, code, out, err = list(results.values())[index]
    assert code == 0, err
    notes = json.loads(out)["notes"]
    assert any("filled" in n for n in notes)  # the cracks were found and closed
    if entry["packaging"] in ("obj", "urdf_inertial", "urdf_mm"):  # UVs keep seams open
        assert any("duplicate vertices" in n for n in notes), notes
    spec = load_object(root / "objects" / entry["name"])
    assert spec.mass == pytest.approx(entry["mass_kg"], rel=1e-4)
    assert spec.grasp_types == tuple(entry["grasp_types"])
    assert np.allclose(spec.size, entry["size_m"], atol=0.0005)  # units and scale honoured
    assert np.allclose(spec.com, 0.0)  # the importer's frame is the centroid, the file's is not
    assert np.linalg.norm(entry["centroid_in_file_m"]) > 0.0025


def _pending(tmp_path, packaging):
    rng = np.random.default_rng(77)
    manifest = write_household_set(tmp_path / "files", household_set(rng, 1, kinds=("bottle",)),
                                   rng, (packaging,))
    entry = manifest["objects"][0]
    return entry, _import(entry, tmp_path / "files", tmp_path / "objects")


def test_non_uniform_urdf_scale_imports_at_its_true_size(tmp_path):
    entry, (code, _, err) = _pending(tmp_path, "urdf_nonuniform")
    assert code == 0, err
    spec = load_object(tmp_path / "objects" / entry["name"])
    assert np.allclose(spec.size, entry["size_m"], atol=0.0005)


def test_urdf_origin_rpy_is_applied(tmp_path):
    entry, (code, _, err) = _pending(tmp_path, "urdf_rpy")
    assert code == 0, err
    spec = load_object(tmp_path / "objects" / entry["name"])
    assert np.allclose(spec.size, entry["size_m"], atol=0.0005)


@pytest.mark.parametrize("index", range(len(KINDS)))
def test_every_object_comes_to_rest_on_the_table(imported, index):
    from graspsim.sim.bullet import connect_direct
    from graspsim.sim.bullet import pybullet as p

    root, results = imported
    entry = list(results.values())[index][0]
    obj = load_object(root / "objects" / entry["name"])
    client = connect_direct()
    try:
        p.setGravity(0, 0, -9.81, physicsClientId=client)
        p.createMultiBody(0, p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client),
                          physicsClientId=client)
        xyz, quat = obj.rest_pose
        body = p.loadURDF(str(obj.urdf_path), xyz, quat, physicsClientId=client)
        for _ in range(480):  # 2 s at 240 Hz
            p.stepSimulation(physicsClientId=client)
        pos, q = p.getBasePositionAndOrientation(body, physicsClientId=client)
        lin, _ = p.getBaseVelocity(body, physicsClientId=client)
    finally:
        p.disconnect(client)
    angle = np.degrees(2 * np.arccos(min(1.0, abs(float(np.dot(q, quat))))))
    assert np.linalg.norm(lin) < 0.01  # at rest, not rolling away
    round_ = entry["kind"] in ("fruit", "small_sphere")  # a scanned ball settles on its facet
    assert angle < (20.0 if round_ else 2.0), angle
    assert np.linalg.norm(np.subtract(pos, xyz)) < (0.008 if round_ else 0.003)


@pytest.mark.parametrize("index", [0, 4, 7])
def test_a_framed_copy_keeps_the_scan_files_origin(imported, index, tmp_path):
    from graspsim.scene.household_files import write_framed_object

    root, results = imported
    entry = list(results.values())[index][0]
    centred = load_object(root / "objects" / entry["name"])
    framed = load_object(write_framed_object(centred.folder, tmp_path / entry["name"]))
    assert framed.shape_type == "urdf" and framed.mass == centred.mass
    assert framed.grasp_types == centred.grasp_types
    assert np.allclose(framed.com, entry["centroid_in_file_m"], atol=0.001)
    assert np.linalg.norm(framed.com) > 0.0025
