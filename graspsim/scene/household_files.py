"""Write a generated household set in public formats: OBJ (with UVs), binary STL, binary PLY, URDF.

Each object becomes one file (or a URDF beside its mesh) in the way public object sets ship
them: OBJ in metres with texture coordinates (so texture seams keep their duplicate vertices),
STL in millimetres, PLY in metres, URDFs with a uniform mesh scale, some with an
``<inertial>`` mass block and PyBullet ``<contact>`` friction. ``manifest.json`` lists every
object with the ``graspsim objects import`` arguments that import it. Pending packagings
(:data:`PENDING_PACKAGINGS`: a non-uniform URDF mesh scale, a URDF whose visual origin turns
a y-up mesh upright) are written apart, for the importer to be tested on once it takes them.
Same generator state, same bytes.
"""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from graspsim.scene.household import HouseholdObject
from graspsim.scene.repair import repair_mesh
from graspsim.scene.scanned import ScannedMesh, scan_style

#: How a file can ship: format, units and wrapper. The importer takes all of these today.
PACKAGINGS = ("obj", "stl_mm", "ply", "urdf_inertial", "urdf_mm")
#: Realistic packagings the importer does not take (yet): written to a separate folder.
PENDING_PACKAGINGS = ("urdf_nonuniform", "urdf_rpy")
MANIFEST = "manifest.json"
_DIGITS = 8


@dataclass(frozen=True)
class WrittenObject:
    """One written object: its manifest entry (plain JSON values)."""

    entry: dict


def _fmt(values) -> str:
    return " ".join(f"{float(x):.{_DIGITS}g}" for x in values)


def write_obj(path: Path, vertices: np.ndarray, faces: np.ndarray, uv: np.ndarray | None,
              comment: str) -> None:
    """A textured OBJ (``v``, ``vt``, ``f v/vt``), fixed number formatting."""
    lines = [f"# {comment}"]
    lines += ["v " + _fmt(v) for v in vertices]
    if uv is not None:
        lines += ["vt " + _fmt(t) for t in uv]
        lines += ["f " + " ".join(f"{i + 1}/{i + 1}" for i in f) for f in faces.tolist()]
    else:
        lines += ["f " + " ".join(str(i + 1) for i in f) for f in faces.tolist()]
    path.write_text("\n".join(lines) + "\n")


def write_stl(path: Path, vertices: np.ndarray, faces: np.ndarray, comment: str) -> None:
    """A binary STL (every triangle with its own three corners and its normal)."""
    tri = vertices[faces].astype(np.float32)
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-30)
    record = np.zeros(len(faces), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    record["n"], record["v"] = normals.astype(np.float32), tri
    header = comment.encode("ascii", "replace")[:80].ljust(80, b" ")
    path.write_bytes(header + struct.pack("<I", len(faces)) + record.tobytes())


def write_ply(path: Path, vertices: np.ndarray, faces: np.ndarray, comment: str) -> None:
    """A binary little-endian PLY (float vertices, uchar-counted int faces)."""
    header = ("ply\nformat binary_little_endian 1.0\n"
              f"comment {comment}\n"
              f"element vertex {len(vertices)}\nproperty float x\nproperty float y\n"
              f"property float z\nelement face {len(faces)}\n"
              "property list uchar int vertex_indices\nend_header\n").encode("ascii")
    record = np.zeros(len(faces), dtype=[("n", "u1"), ("i", "<i4", 3)])
    record["n"], record["i"] = 3, faces
    path.write_bytes(header + vertices.astype("<f4").tobytes() + record.tobytes())


def urdf_text(name: str, mesh_file: str, scale, mass: float | None = None,
              com=None, inertia: np.ndarray | None = None, friction: float | None = None,
              rpy=(0.0, 0.0, 0.0)) -> str:
    """A single-link object URDF around a mesh (visual and collision), as object sets write."""
    geometry = (f'<origin xyz="0 0 0" rpy="{_fmt(rpy)}"/>\n      <geometry><mesh '
                f'filename="{mesh_file}" scale="{_fmt(scale)}"/></geometry>')
    lines = ['<?xml version="1.0"?>', f'<robot name="{name}">', f'  <link name="{name}_link">']
    if friction is not None:
        lines += ["    <contact>", f'      <lateral_friction value="{friction:.3g}"/>',
                  '      <rolling_friction value="0.0001"/>',
                  '      <spinning_friction value="0.002"/>', "    </contact>"]
    if mass is not None:
        i = np.asarray(inertia, float)
        lines += ["    <inertial>", f'      <origin xyz="{_fmt(com)}" rpy="0 0 0"/>',
                  f'      <mass value="{mass:.6g}"/>',
                  f'      <inertia ixx="{i[0, 0]:.6g}" ixy="{i[0, 1]:.6g}" ixz="{i[0, 2]:.6g}" '
                  f'iyy="{i[1, 1]:.6g}" iyz="{i[1, 2]:.6g}" izz="{i[2, 2]:.6g}"/>',
                  "    </inertial>"]
    for tag in ("visual", "collision"):
        lines += [f"    <{tag}>", f"      {geometry}", f"    </{tag}>"]
    lines += ["  </link>", "</robot>"]
    return "\n".join(lines) + "\n"


def _mass_properties(scan: ScannedMesh, mass: float):
    closed, _ = repair_mesh(trimesh.Trimesh(scan.vertices, scan.faces, process=False))
    props = closed.mass_properties
    inertia = np.asarray(props["inertia"]) * mass / max(float(props["volume"]), 1e-12)
    return list(np.asarray(props["center_mass"])), inertia


def write_object(folder: Path, obj: HouseholdObject, scan: ScannedMesh, packaging: str,
                 rng: np.random.Generator) -> WrittenObject:
    """Write one scanned object in ``packaging`` into ``folder``; returns its manifest entry."""
    folder.mkdir(parents=True, exist_ok=True)
    v, f, name = scan.vertices, scan.faces, obj.name
    comment = f"{name}: {obj.description} (graspsim household generator)"
    args: list[str] = []
    scale = 1.0
    if packaging == "obj":
        file = f"{name}.obj"
        write_obj(folder / file, v, f, scan.uv, comment)
    elif packaging == "stl_mm":
        file, scale = f"{name}.stl", 0.001
        write_stl(folder / file, v * 1000.0, f, comment)
    elif packaging == "ply":
        file = f"{name}.ply"
        write_ply(folder / file, v, f, comment)
    elif packaging in ("urdf_inertial", "urdf_mm", *PENDING_PACKAGINGS):
        mesh_file, file = f"{name}.obj", f"{name}.urdf"
        units = 1000.0 if packaging != "urdf_inertial" else 1.0
        mesh_scale = [1.0 / units] * 3
        rpy = (0.0, 0.0, 0.0)
        stored = v * units
        if packaging == "urdf_nonuniform":  # stored squashed, the URDF scale stretches it
            stretch = np.array([1.0, 1.0, float(rng.uniform(1.15, 1.35))])
            stored, mesh_scale = stored / stretch, list(np.asarray(mesh_scale) * stretch)
        elif packaging == "urdf_rpy":  # stored y-up, the URDF's origin turns it z-up
            stored, rpy = stored @ np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]]).T, \
                (float(np.pi / 2), 0.0, 0.0)
        write_obj(folder / mesh_file, stored, f, scan.uv, comment)
        with_mass = packaging != "urdf_mm"
        com, inertia = _mass_properties(scan, obj.mass) if with_mass else (None, None)
        friction = float(rng.uniform(0.6, 1.0)) if rng.random() < 0.5 else None
        (folder / file).write_text(urdf_text(name, mesh_file, mesh_scale,
                                             obj.mass if with_mass else None, com, inertia,
                                             friction, rpy))
        if not with_mass:
            args += ["--mass", f"{obj.mass:g}"]
    else:
        raise ValueError(f"unknown packaging {packaging!r}")
    if not file.endswith(".urdf"):
        args += ["--mass", f"{obj.mass:g}"]
        if scale != 1.0:
            args += ["--scale", f"{scale:g}"]
    for t in obj.grasp_types:
        args += ["--grasp-type", t]
    lo, hi = v.min(axis=0), v.max(axis=0)
    entry = {"name": name, "kind": obj.kind, "variant": obj.variant,
             "description": obj.description, "grasp_types": list(obj.grasp_types),
             "mass_kg": obj.mass, "dims_m": {k: round(x, 6) for k, x in obj.dims.items()},
             "size_m": [round(float(x), 6) for x in hi - lo], "file": file,
             "packaging": packaging, "import_args": [file, "--name", name, *args],
             "noise_sigma_m": round(scan.noise_sigma, 6), "seams": scan.seams,
             "unwelded_vertices": scan.unwelded, "crack_faces": scan.crack_faces,
             "origin": scan.origin, "centroid_in_file_m": [round(c, 6) for c in scan.centroid],
             "vertices": int(len(v)), "faces": int(len(f))}
    return WrittenObject(entry)


def write_household_set(folder: str | Path, objects: list[HouseholdObject],
                        rng: np.random.Generator,
                        packagings: tuple[str, ...] = PACKAGINGS) -> dict:
    """Scan-style and write every object (packagings cycled), plus manifest.json; returns it."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    entries = []
    for i, obj in enumerate(objects):
        scan = scan_style(obj.vertices, obj.faces, rng, obj.max_noise)
        entries.append(write_object(folder, obj, scan, packagings[i % len(packagings)],
                                    rng).entry)
    manifest = {"generator": "graspsim.scene.household", "objects": entries}
    (folder / MANIFEST).write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    return manifest


def read_manifest(folder: str | Path) -> dict:
    """The manifest.json a :func:`write_household_set` call wrote into ``folder``."""
    return json.loads((Path(folder) / MANIFEST).read_text())


def import_argv(entry: dict, folder: str | Path, out_dir: str | Path,
                decompose: str = "vhacd") -> list[str]:
    """The ``graspsim objects import`` arguments (after ``graspsim``) for one manifest entry."""
    file, *rest = entry["import_args"]
    return ["objects", "import", str(Path(folder) / file), *rest, "-o",
            str(Path(out_dir) / entry["name"]), "--decompose", decompose, "--json"]


def write_framed_object(imported: str | Path, folder: str | Path) -> Path:
    """An imported object again in its file's frame: object.yaml referencing a URDF.

    ``objects import`` moves an object's origin to its centre of mass; a user who points an
    object.yaml at a public set's URDF keeps the file's origin (at the base, a corner, ...).
    This writes that second kind from an imported folder (same meshes and collision parts,
    origin where the scan file had it), so a planner can be tested on frames it cannot assume.
    """
    import shutil

    import yaml

    from graspsim.scene.spec import load_object

    spec = load_object(imported)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    com = -np.asarray(spec.visual[0].xyz, float)  # the import shifted the file frame by -com
    files = {g.filename for g in (*spec.visual, *spec.collision)}
    for name in sorted(files):
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(spec.folder / name, folder / name)
    i = spec.inertia
    lines = ['<?xml version="1.0"?>', f'<robot name="{spec.name}">', '  <link name="object">',
             "    <contact>", f'      <lateral_friction value="{spec.friction[0]:.6g}"/>',
             f'      <spinning_friction value="{spec.friction[1]:.6g}"/>',
             f'      <rolling_friction value="{spec.friction[2]:.6g}"/>', "    </contact>",
             "    <inertial>", f'      <origin xyz="{_fmt(com)}" rpy="0 0 0"/>',
             f'      <mass value="{spec.mass:.6g}"/>',
             f'      <inertia ixx="{i[0, 0]:.6g}" ixy="{i[0, 1]:.6g}" ixz="{i[0, 2]:.6g}" '
             f'iyy="{i[1, 1]:.6g}" iyz="{i[1, 2]:.6g}" izz="{i[2, 2]:.6g}"/>', "    </inertial>"]
    for tag, geoms in (("visual", spec.visual), ("collision", spec.collision)):
        for g in geoms:
            lines += [f"    <{tag}>", '      <origin xyz="0 0 0" rpy="0 0 0"/>',
                      f'      <geometry><mesh filename="{g.filename}" scale="1 1 1"/></geometry>',
                      f"    </{tag}>"]
    (folder / "object.urdf").write_text("\n".join([*lines, "  </link>", "</robot>", ""]))
    data = {"name": spec.name, "description": spec.description + " (file frame kept)",
            "shape": {"type": "urdf", "file": "object.urdf"},
            "friction": dict(zip(("lateral", "spinning", "rolling"), spec.friction,
                                 strict=True)),
            "grasp_types": list(spec.grasp_types), "color": list(spec.color)}
    (folder / "object.yaml").write_text(yaml.safe_dump(data, sort_keys=False))
    return folder / "object.yaml"


def main(argv: list[str] | None = None) -> int:
    """``python -m graspsim.scene.household_files OUT [--count N] [--seed S]``: write a set."""
    import argparse
    import shlex

    from graspsim.scene.household import KINDS, household_set

    p = argparse.ArgumentParser(description="Write a seeded set of scanned-style household "
                                "objects (OBJ/STL/PLY/URDF + manifest.json) and print the "
                                "graspsim objects import command of each.")
    p.add_argument("out", help="folder to write (files and manifest.json)")
    p.add_argument("--count", type=int, default=len(KINDS), help="objects (default one a kind)")
    p.add_argument("--seed", type=int, default=0, help="generator seed (same seed, same files)")
    p.add_argument("--prefix", default="", help="prefix of every object name")
    args = p.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    manifest = write_household_set(args.out, household_set(rng, args.count, prefix=args.prefix),
                                   rng)
    for entry in manifest["objects"]:
        print("graspsim " + shlex.join(import_argv(entry, args.out, "objects")[:-1]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
