"""How the two mesh objects of the shipped library were made (rerun to rebuild them).

``python -m graspsim.scene.shipped`` regenerates ``objects/bottle_60`` and
``objects/bag_handle`` through the same import path users take (check, V-HACD, write).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import trimesh

from graspsim.assets import data_dir
from graspsim.model.geometry import write_obj

#: Bottle profile (radius, height) in metres: 60 mm body, shoulder, 26 mm neck, 200 mm tall.
BOTTLE_PROFILE = (
    (0.0, 0.0), (0.028, 0.0), (0.03, 0.002), (0.03, 0.13), (0.026, 0.15),
    (0.016, 0.165), (0.013, 0.172), (0.013, 0.2), (0.0, 0.2),
)


def bottle_mesh() -> trimesh.Trimesh:
    """A 60 mm x 200 mm bottle: the profile revolved about z (concave at the shoulder)."""
    return trimesh.creation.revolve(np.array(BOTTLE_PROFILE), sections=48)


def arch_mesh(r_in: float, r_out: float, depth: float, n: int = 24) -> trimesh.Trimesh:
    """A half annulus in the x-z plane, ``depth`` thick along y, its two feet on z = 0."""
    theta = np.linspace(0.0, np.pi, n + 1)
    verts = []
    for y in (-depth / 2, depth / 2):
        for r in (r_out, r_in):
            verts += [(r * np.cos(t), y, r * np.sin(t)) for t in theta]
    verts = np.array(verts)
    m = n + 1

    def idx(side: int, ring: int, k: int) -> int:
        return (2 * side + ring) * m + k

    faces = []
    for k in range(n):
        for ring in (0, 1):  # outer and inner curved surfaces
            a, b = idx(0, ring, k), idx(0, ring, k + 1)
            c, d = idx(1, ring, k + 1), idx(1, ring, k)
            faces += [(a, b, c), (a, c, d)]
        for side in (0, 1):  # flat front and back faces
            a, b = idx(side, 0, k), idx(side, 0, k + 1)
            c, d = idx(side, 1, k + 1), idx(side, 1, k)
            faces += [(a, b, c), (a, c, d)]
    for k in (0, n):  # the two feet
        a, b, c, d = idx(0, 0, k), idx(0, 1, k), idx(1, 1, k), idx(1, 0, k)
        faces += [(a, b, c), (a, c, d)]
    mesh = trimesh.Trimesh(verts, np.array(faces), process=True)
    trimesh.repair.fix_normals(mesh)
    return mesh


def bag_handle_mesh() -> trimesh.Trimesh:
    """A carrier-bag handle: a 12 mm thick arch (86 mm span, 43 mm high inside) on a base plate."""
    plate_h = 0.006
    arch = arch_mesh(0.043, 0.055, 0.02)
    arch.apply_translation((0.0, 0.0, plate_h))
    plate = trimesh.creation.box(extents=(0.14, 0.05, plate_h))
    plate.apply_translation((0.0, 0.0, plate_h / 2))
    return trimesh.util.concatenate([plate, arch])


SHIPPED_MESHES = {
    "bottle_60": dict(
        build=bottle_mesh, mass=0.3, grasp_types=("cylindrical", "power"),
        friction=(0.8, 0.002, 0.0001), color=(0.3, 0.6, 0.35, 1.0),
        description="plastic bottle, 60 mm diameter x 200 mm, kept light (0.3 kg)",
    ),
    "bag_handle": dict(
        build=bag_handle_mesh, mass=0.2, grasp_types=("hook",),
        friction=(0.8, 0.002, 0.0001), color=(0.9, 0.55, 0.1, 1.0),
        description="a bag handle: arch on a 140 x 50 mm plate, 43 mm inside height, for hooking",
    ),
}


def rebuild(name: str, out_root: Path | None = None):
    """Regenerate one shipped mesh object through import_mesh; returns (spec, notes)."""
    from graspsim.scene.importer import import_mesh

    recipe = dict(SHIPPED_MESHES[name])
    build = recipe.pop("build")
    with tempfile.TemporaryDirectory() as tmp:
        raw = Path(tmp) / f"{name}.obj"
        write_obj(build(), raw)
        out = (out_root or data_dir("objects")) / name
        return import_mesh(raw, name, out_dir=out, overwrite=True, **recipe)


if __name__ == "__main__":
    for shipped in SHIPPED_MESHES:
        spec, notes = rebuild(shipped)
        print(shipped, spec.mass, [round(s, 4) for s in spec.size], "; ".join(notes))
