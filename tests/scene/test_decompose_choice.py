"""`objects import --decompose none|vhacd|coacd`: the choice and its part count in the report."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest
import trimesh

from graspsim.cli import main
from graspsim.scene import load_object


@pytest.fixture()
def ring(tmp_path):
    """A small concave mesh: a hexagonal ring (hull/volume 1.33)."""
    path = tmp_path / "ring.obj"
    trimesh.creation.annulus(r_min=0.02, r_max=0.04, height=0.02, sections=6).export(path)
    return path


def _import(capsys, ring, out, method):
    code = main(["objects", "import", str(ring), "--name", "ring", "--mass", "0.1", "-o",
                 str(out), "--decompose", method, "--json"])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.mark.parametrize(("method", "label"), [("vhacd", "V-HACD"), ("coacd", "CoACD")])
def test_decomposition_choice_reports_its_parts(ring, tmp_path, capsys, method, label):
    if method == "coacd":
        pytest.importorskip("coacd")
    code, out, err = _import(capsys, ring, tmp_path / method, method)
    assert code == 0, err
    info = json.loads(out)
    parts = info["collision_parts"]
    assert info["decompose"] == method and parts >= 2
    assert f"decomposed into {parts} convex parts ({label})" in info["notes"]
    obj = load_object(tmp_path / method)
    assert len(obj.collision) == parts
    assert sorted(p.name for p in (tmp_path / method / "collision").iterdir()) == [
        f"part_{i:02d}.obj" for i in range(parts)]
    # the parts fill the ring, not its hole: no part holds the centre, one holds the rim
    hulls = [trimesh.load(tmp_path / method / f"collision/part_{i:02d}.obj", force="mesh")
             for i in range(parts)]
    assert not any(_inside(h, (0.0, 0.0, 0.0)) for h in hulls)
    assert any(_inside(h, (0.03, 0.0, 0.0)) for h in hulls)


def _inside(hull: trimesh.Trimesh, point) -> bool:
    """A point strictly inside a convex mesh (behind every face)."""
    d = np.einsum("ij,ij->i", hull.face_normals, hull.triangles_center - np.asarray(point))
    return bool(np.all(d > 0))


def test_no_decomposition_keeps_one_hull(ring, tmp_path, capsys):
    code, out, err = _import(capsys, ring, tmp_path / "none", "none")
    assert code == 0, err
    info = json.loads(out)
    assert info["collision_parts"] == 1 and info["decompose"] == "none"
    assert any("not decomposed" in n and "convex hull" in n for n in info["notes"])
    assert len(load_object(tmp_path / "none").collision) == 1


def test_coacd_is_seeded_and_deterministic(ring):
    pytest.importorskip("coacd")
    from graspsim.sim.decompose import coacd_decomposition

    mesh = trimesh.load(ring, force="mesh")
    a = coacd_decomposition(mesh.vertices, mesh.faces, np.random.default_rng(3))
    b = coacd_decomposition(mesh.vertices, mesh.faces, np.random.default_rng(3))
    assert len(a) == len(b) and all(np.array_equal(x[0], y[0]) for x, y in zip(a, b, strict=True))


def test_missing_coacd_is_one_clear_line(ring, tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "coacd", None)  # import coacd -> ImportError
    code, out, err = _import(capsys, ring, tmp_path / "c", "coacd")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "pip install coacd" in err and "Traceback" not in err
    assert not (tmp_path / "c" / "object.yaml").exists()
