"""Mesh paths of an imported URDF resolved, its meshes copied or its collision meshes replaced
by primitives, and the URDF written into the new hand's folder.

``package://PKG/rest`` is looked for in the URDF's folder and each folder above it (as
``PKG/rest``, or ``rest`` under a folder named PKG) and in ``ROS_PACKAGE_PATH``; a relative
path is relative to the URDF; ``file://`` is an absolute path. A mesh that is not found is a
SpecError naming the URDF, the link and the shape.
"""

from __future__ import annotations

import os
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np

from graspsim.errors import SpecError
from graspsim.model.geometry import Geometry
from graspsim.model.transforms import matrix_to_rpy
from graspsim.model.urdf import UrdfLink, UrdfModel, UrdfShape, inertial_xml, joint_xml, shape_xml

#: What ``--collision`` may say: keep collision meshes, or replace them by fitted primitives.
COLLISION_MODES = ("primitives", "mesh")
#: a mesh whose longest bounding-box side exceeds this times the next becomes a capsule
CAPSULE_RATIO = 1.3
MESH_FOLDER = "meshes"


def _candidates(urdf: Path, filename: str) -> list[Path]:
    if filename.startswith("file://"):
        return [Path(filename.removeprefix("file://"))]
    if not filename.startswith("package://"):
        path = Path(filename)
        return [path if path.is_absolute() else urdf.parent / path]
    rest = filename.removeprefix("package://")
    package, _, inner = rest.partition("/")
    bases = [urdf.parent, *urdf.parent.parents]
    bases += [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    out = []
    for base in bases:
        out.append(base / inner if base.name == package else base / package / inner)
    out.append(urdf.parent / inner)  # a URDF shipped inside its package with meshes beside it
    return out


def resolve_mesh(urdf: Path, filename: str, where: str) -> Path:
    """The file a URDF mesh ``filename`` names; SpecError naming ``where`` when none exists."""
    candidates = _candidates(Path(urdf), filename)
    for path in candidates:
        if path.is_file():
            return path.resolve()
    looked = ", ".join(str(p) for p in candidates[:3]) + (" ..." if len(candidates) > 3 else "")
    raise SpecError(urdf, where, f"mesh {filename!r} not found (looked in {looked})")


def resolve_meshes(model: UrdfModel) -> UrdfModel:
    """The model with every mesh shape's ``mesh_path`` pointing at its resolved file."""
    links = {}
    for name, link in model.links.items():
        groups = {}
        for tag in ("visuals", "collisions"):
            shapes = []
            for i, s in enumerate(getattr(link, tag)):
                g = s.geometry
                if g.type == "mesh":
                    where = f"link {name} {tag[:-1]}[{i}]"
                    g = replace(g, mesh_path=resolve_mesh(model.path, g.filename or "", where))
                shapes.append(replace(s, geometry=g))
            groups[tag] = tuple(shapes)
        links[name] = replace(link, **groups)
    return replace(model, links=links)


def fitted_primitive(g: Geometry, where: str, source: Path) -> Geometry:
    """A capsule (elongated meshes) or a box fitted to the oriented bounding box of a mesh."""
    try:
        mesh = g.mesh()
    except ValueError as exc:
        raise SpecError(source, where, str(exc)) from None
    box = mesh.bounding_box_oriented
    frame = np.asarray(box.primitive.transform, dtype=float)
    extents = np.asarray(box.primitive.extents, dtype=float)
    order = np.argsort(-extents, kind="stable")
    axes = frame[:3, :3][:, order]
    if np.linalg.det(axes) < 0:
        axes[:, 2] = -axes[:, 2]
    ext = extents[order]
    centre = tuple(float(v) for v in frame[:3, 3])
    if ext[0] > CAPSULE_RATIO * ext[1]:  # capsule along the long side (z of the shape)
        rot = np.column_stack([axes[:, 1], axes[:, 2], axes[:, 0]])
        radius = float(0.25 * (ext[1] + ext[2]))
        length = max(float(ext[0]) - 2.0 * radius, 1e-4)
        return Geometry("capsule", centre, matrix_to_rpy(rot), radius=radius, length=length)
    return Geometry("box", centre, matrix_to_rpy(axes), size=tuple(float(v) for v in ext))


def _copy_name(path: Path, taken: dict[Path, str]) -> str:
    if path in taken:
        return taken[path]
    name, k = path.name, 1
    while name in taken.values():
        name = f"{path.stem}_{k}{path.suffix}"
        k += 1
    taken[path] = name
    return name


def prepare_shapes(model: UrdfModel, collision: str, folder: Path) -> tuple[UrdfModel, dict]:
    """The model as the new hand's URDF will hold it: meshes copied into ``folder/meshes``
    (filenames rewritten) and, with ``collision='primitives'``, collision meshes replaced by
    fitted primitives. Returns the model and counts of what was done (for the report)."""
    if collision not in COLLISION_MODES:
        raise SpecError(model.path, "--collision", f"expected one of {COLLISION_MODES}")
    taken: dict[Path, str] = {}
    counts = {"meshes_copied": 0, "collision_meshes": 0, "primitives_fitted": 0}
    links: dict[str, UrdfLink] = {}
    for name, link in model.links.items():
        groups = {}
        for tag in ("visuals", "collisions"):
            shapes = []
            for i, s in enumerate(getattr(link, tag)):
                g = s.geometry
                if g.type == "mesh" and tag == "collisions" and collision == "primitives":
                    g = fitted_primitive(g, f"link {name} collision[{i}]", model.path)
                    counts["primitives_fitted"] += 1
                elif g.type == "mesh":
                    copy = _copy_name(Path(g.mesh_path), taken)
                    g = replace(g, filename=f"{MESH_FOLDER}/{copy}",
                                mesh_path=folder / MESH_FOLDER / copy)
                    counts["collision_meshes"] += tag == "collisions"
                shapes.append(UrdfShape(g, s.rgba))
            groups[tag] = tuple(shapes)
        links[name] = replace(link, **groups)
    if taken:
        (folder / MESH_FOLDER).mkdir(parents=True, exist_ok=True)
        for source, copy in sorted(taken.items(), key=lambda kv: kv[1]):
            shutil.copyfile(source, folder / MESH_FOLDER / copy)
        counts["meshes_copied"] = len(taken)
    return replace(model, links=links), counts


def _link_xml(link: UrdfLink) -> list[str]:
    lines = [f'  <link name="{link.name}">']
    if link.inertial is not None:
        i = link.inertial
        lines += inertial_xml(i.mass, i.com, (0.0, 0.0, 0.0), i.inertia)
    for k, s in enumerate(link.visuals):
        if s.rgba is not None:
            lines += shape_xml("visual", s.geometry, f"{link.name}_color{k}", s.rgba)
        else:
            lines += shape_xml("visual", s.geometry)
    for s in link.collisions:
        lines += shape_xml("collision", s.geometry)
    lines.append("  </link>")
    return lines


def model_urdf(model: UrdfModel, note: str) -> str:
    """The URDF text of a (prepared) model: links depth-first from the root, then joints."""
    out = ['<?xml version="1.0"?>', f"<!-- {note} -->", f'<robot name="{model.name or "hand"}">']
    out += _link_xml(model.links[model.root])
    for j in model.joints:
        out += _link_xml(model.links[j.child])
        jtype = "fixed" if j.type == "fixed" else "revolute"
        out += joint_xml(j.name, jtype, j.parent, j.child, j.xyz, j.rpy, j.axis,
                         (j.lower, j.upper, j.effort, j.velocity), j.mimic)
    out.append("</robot>")
    return "\n".join(out) + "\n"
