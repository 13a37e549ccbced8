"""The household generator: determinism, household sizes and masses, scanned-style meshes."""

import numpy as np
import pytest
import trimesh

from graspsim.errors import GraspSimError
from graspsim.scene.household import (
    GRASP_DIMENSIONS,
    KINDS,
    MASS_RANGE,
    MAX_EXTENT,
    household_set,
    make_object,
)
from graspsim.scene.household_files import read_manifest, write_household_set
from graspsim.scene.scanned import ORIGINS, add_noise, open_cracks, scan_style
from graspsim.types import GRASP_TYPES

#: Three objects of every kind, one seed: the sample every property below is checked on.
SAMPLE = household_set(np.random.default_rng(123), 3 * len(KINDS))


def test_same_seed_same_objects_and_another_seed_others():
    a = household_set(np.random.default_rng(5), len(KINDS))
    b = household_set(np.random.default_rng(5), len(KINDS))
    c = household_set(np.random.default_rng(6), len(KINDS))
    for x, y in zip(a, b, strict=True):
        assert x.name == y.name and x.mass == y.mass and x.dims == y.dims
        assert np.array_equal(x.vertices, y.vertices) and np.array_equal(x.faces, y.faces)
    assert any(x.mass != z.mass or x.vertices.shape != z.vertices.shape
               or not np.allclose(x.vertices, z.vertices) for x, z in zip(a, c, strict=True))


def test_same_seed_writes_the_same_bytes(tmp_path):
    for run in ("a", "b"):
        rng = np.random.default_rng(11)
        write_household_set(tmp_path / run, household_set(rng, len(KINDS)), rng)
    files = sorted(p.name for p in (tmp_path / "a").iterdir())
    assert files == sorted(p.name for p in (tmp_path / "b").iterdir())
    assert {p.rsplit(".", 1)[1] for p in files} >= {"obj", "stl", "ply", "urdf", "json"}
    for name in files:
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name
    rng = np.random.default_rng(12)
    write_household_set(tmp_path / "c", household_set(rng, len(KINDS)), rng)
    assert read_manifest(tmp_path / "c") != read_manifest(tmp_path / "a")


def test_every_grasp_type_has_objects_and_every_object_valid_types():
    covered = set()
    for obj in SAMPLE:
        assert obj.grasp_types and set(obj.grasp_types) <= set(GRASP_TYPES), obj.name
        covered |= set(obj.grasp_types)
    assert covered == set(GRASP_TYPES)


@pytest.mark.parametrize("obj", SAMPLE, ids=lambda o: o.name)
def test_clean_shells_are_closed_and_outward(obj):
    mesh = trimesh.Trimesh(obj.vertices, obj.faces, process=True)
    assert mesh.is_watertight and mesh.is_winding_consistent
    assert mesh.volume > 0
    for shell in mesh.split(only_watertight=False):
        assert shell.volume > 0  # every shell points outward


@pytest.mark.parametrize("obj", SAMPLE, ids=lambda o: o.name)
def test_masses_and_sizes_are_household(obj):
    assert MASS_RANGE[0] <= obj.mass <= MASS_RANGE[1]
    extents = obj.vertices.max(axis=0) - obj.vertices.min(axis=0)
    assert 0.012 <= extents.min() and extents.max() <= MAX_EXTENT
    assert abs(obj.vertices[:, 2].min()) < 1e-9  # resting on z = 0 before the scan moves it
    for grasp in obj.grasp_types:
        for dim, lo, hi in GRASP_DIMENSIONS[grasp]:
            assert lo <= obj.dims[dim] <= hi, (grasp, dim, obj.dims[dim])


@pytest.mark.parametrize("obj", [o for o in SAMPLE if o.kind in ("can", "bottle", "small_sphere")],
                         ids=lambda o: o.name)
def test_declared_diameter_is_the_mesh_diameter(obj):
    extents = obj.vertices.max(axis=0) - obj.vertices.min(axis=0)
    declared = obj.dims.get("diameter", obj.dims["width"])
    assert abs(min(extents[:2]) - declared) < 0.0015


def test_unknown_kind_names_the_known_ones():
    with pytest.raises(GraspSimError, match="known: can"):
        make_object("teapot", np.random.default_rng(0))


def test_noise_moves_vertices_by_about_sigma_along_normals():
    obj = make_object("box", np.random.default_rng(3))
    moved = add_noise(obj.vertices, obj.faces, np.random.default_rng(4), 0.0004)
    normals = trimesh.Trimesh(obj.vertices, obj.faces, process=False).vertex_normals
    along = np.einsum("ij,ij->i", moved - obj.vertices, normals)
    assert 0.00034 < along.std() < 0.00046


@pytest.mark.parametrize("obj", SAMPLE, ids=lambda o: o.name)
def test_scans_have_seams_cracks_noise_and_an_origin_off_the_centroid(obj):
    scan = scan_style(obj.vertices, obj.faces, np.random.default_rng(len(obj.name)),
                      obj.max_noise)
    assert 0.0002 - 1e-12 <= scan.noise_sigma <= min(0.0005, max(obj.max_noise, 0.0002))
    # seams: copies of one position, told apart by their texture coordinates
    positions = np.unique(scan.vertices, axis=0)
    assert scan.unwelded > 0 and len(scan.vertices) - len(positions) == scan.unwelded
    pairs = np.unique(np.hstack([scan.vertices, scan.uv]), axis=0)
    assert len(pairs) == len(scan.vertices)
    # cracks: once welded, small holes of 3-4 edges, as many as were cut
    welded = trimesh.Trimesh(scan.vertices, scan.faces, process=True)
    assert not welded.is_watertight
    from graspsim.scene.repair import boundary_loops

    holes = boundary_loops(welded)
    assert 1 <= len(holes) <= scan.crack_faces and all(len(h.loop) <= 4 for h in holes)
    # origin: at the base, a corner or a few millimetres off; never on the centroid
    assert scan.origin in ORIGINS
    assert np.linalg.norm(scan.centroid) > 0.0025


def test_a_set_uses_every_origin_and_uneven_triangles():
    rng = np.random.default_rng(9)
    scans = [scan_style(o.vertices, o.faces, rng, o.max_noise) for o in SAMPLE]
    assert {s.origin for s in scans} == set(ORIGINS)
    areas = trimesh.Trimesh(scans[0].vertices, scans[0].faces, process=False).area_faces
    assert np.percentile(areas, 95) > 4 * np.percentile(areas, 5)


def test_cracks_share_no_vertex():
    obj = make_object("can", np.random.default_rng(2))
    faces = open_cracks(obj.faces, np.random.default_rng(1), 3)
    mesh = trimesh.Trimesh(obj.vertices, faces, process=False)
    from graspsim.scene.repair import boundary_loops

    loops = boundary_loops(mesh)
    assert len(loops) == 3
    assert len({v for h in loops for v in h.loop}) == sum(len(h.loop) for h in loops)
