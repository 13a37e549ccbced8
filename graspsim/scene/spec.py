"""Object specs: ``objects/<name>/object.yaml`` parsed, validated and turned into an ObjectSpec.

The object frame has its origin at the centre of mass (for generated URDFs; a referenced
URDF keeps its own link frame and reports its CoM in ``com``). Axes are those of the file
the shape was described in. The schema is documented in ``objects/README.md``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from graspsim.assets import list_names, resolve
from graspsim.errors import SpecError
from graspsim.model.fields import FieldReader, read_yaml_mapping
from graspsim.model.geometry import PRIMITIVE_FIELDS, Geometry, mesh_mass_properties
from graspsim.model.transforms import rpy_to_matrix, rpy_to_quat
from graspsim.types import GRASP_TYPES

MARKER = "object.yaml"
URDF_NAME = "object.urdf"
SHAPE_TYPES = (*PRIMITIVE_FIELDS, "compound", "mesh", "urdf")
_TOP_KEYS = {"name", "description", "shape", "mass", "density", "friction", "rest",
             "grasp_types", "color"}
#: A mesh whose convex hull is this much larger than itself needs convex collision parts.
CONCAVE_RATIO = 1.01


@dataclass(frozen=True)
class ObjectSpec:
    """A validated graspable object: geometry, mass properties, friction and resting pose."""

    name: str
    source: Path
    urdf_path: Path
    shape_type: str
    mass: float
    com: tuple[float, float, float]
    inertia: np.ndarray = field(repr=False)
    size: tuple[float, float, float] = (0.0, 0.0, 0.0)
    max_radius: float = 0.0
    friction: tuple[float, float, float] = (1.0, 0.0, 0.0)
    grasp_types: tuple[str, ...] = ()
    rest_pose: tuple[tuple[float, float, float], tuple[float, float, float, float]] = (
        (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    color: tuple[float, float, float, float] = (0.7, 0.7, 0.7, 1.0)
    description: str = ""
    visual: tuple[Geometry, ...] = field(default=(), repr=False)
    collision: tuple[Geometry, ...] = field(default=(), repr=False)
    generated_urdf: bool = True
    _vertices: np.ndarray = field(default=None, repr=False, compare=False)
    _faces: np.ndarray = field(default=None, repr=False, compare=False)

    @property
    def folder(self) -> Path:
        """The folder holding object.yaml (mesh file names are relative to it)."""
        return self.source.parent

    def trimesh(self) -> trimesh.Trimesh:
        """The collision geometry as one closed mesh in the object frame (a fresh copy)."""
        return trimesh.Trimesh(self._vertices.copy(), self._faces.copy(), process=False)


def list_objects() -> list[str]:
    """Names of the shipped objects (folders of objects/ holding an object.yaml)."""
    return list_names("objects", MARKER)


def load_object(name_or_path: str | os.PathLike, write_urdf: bool = True) -> ObjectSpec:
    """Load and validate an object by shipped name or path; writes its URDF if missing or stale."""
    source = resolve("objects", name_or_path, MARKER).resolve()
    spec = parse_object(source)
    if write_urdf and spec.generated_urdf:
        from graspsim.scene.urdf import write_object_urdf

        write_object_urdf(spec, only_if_changed=True)
    return spec


def parse_object(source: Path) -> ObjectSpec:
    """Parse one object.yaml into an ObjectSpec without touching any file."""
    source = Path(source)
    data = _read_yaml(source)
    unknown = sorted(set(data) - _TOP_KEYS)
    if unknown:
        allowed = ", ".join(sorted(_TOP_KEYS))
        raise SpecError(source, unknown[0], f"unknown field (allowed: {allowed})")
    name = data.get("name", source.parent.name)
    if not isinstance(name, str) or not name:
        raise SpecError(source, "name", "expected a non-empty string")
    shape = data.get("shape")
    if not isinstance(shape, dict):
        raise SpecError(source, "shape", "missing or not a mapping with a 'type' field")
    kind = shape.get("type")
    if kind not in SHAPE_TYPES:
        expected = ", ".join(SHAPE_TYPES)
        raise SpecError(source, "shape.type", f"got {kind!r}, expected one of {expected}")

    if kind == "urdf":
        built = _urdf_shape(source, shape, data)
    else:
        built = _generated_shape(source, kind, shape, data)
    mesh, visual, collision, mass, com, inertia, urdf_path, contact_vertices = built

    _check_inertia(source, inertia)
    friction = _friction(source, data.get("friction"))
    grasp_types = _grasp_types(source, data.get("grasp_types"))
    rest_pose = _rest_pose(source, data.get("rest", {}), contact_vertices)
    color = _color(source, data.get("color", [0.7, 0.7, 0.7, 1.0]))
    description = data.get("description", "")
    if not isinstance(description, str):
        raise SpecError(source, "description", "expected a string")
    vertices = np.asarray(mesh.vertices, dtype=float)
    return ObjectSpec(
        name=name,
        source=source,
        urdf_path=urdf_path,
        shape_type=kind,
        mass=mass,
        com=tuple(float(v) for v in com),
        inertia=inertia,
        size=tuple(float(v) for v in mesh.extents),
        max_radius=float(np.max(np.linalg.norm(vertices - np.asarray(com), axis=1))),
        friction=friction,
        grasp_types=grasp_types,
        rest_pose=rest_pose,
        color=color,
        description=description,
        visual=visual,
        collision=collision,
        generated_urdf=kind != "urdf",
        _vertices=vertices,
        _faces=np.asarray(mesh.faces, dtype=np.int64),
    )


# ----------------------------------------------------------------------------- shapes


def _generated_shape(source: Path, kind: str, shape: dict, data: dict):
    folder = source.parent
    if kind in PRIMITIVE_FIELDS:
        geoms = (_primitive_geom(source, "shape", shape, posed=False),)
        visual = collision = geoms
    elif kind == "compound":
        parts = shape.get("parts")
        if not isinstance(parts, list) or not parts:
            raise SpecError(source, "shape.parts", "expected a non-empty list of primitives")
        geoms = tuple(_primitive_geom(source, f"shape.parts[{i}]", p, posed=True)
                      for i, p in enumerate(parts))
        visual = collision = geoms
    else:  # mesh
        visual_geom = _mesh_geom(source, "shape.file", shape.get("file"), shape.get("scale", 1.0))
        visual = (visual_geom,)
        parts = shape.get("collision")
        if parts is None:
            collision = visual
        elif isinstance(parts, list) and parts:
            scale = shape.get("scale", 1.0)
            collision = tuple(_mesh_geom(source, f"shape.collision[{i}]", p, scale)
                              for i, p in enumerate(parts))
        else:
            raise SpecError(source, "shape.collision", "expected a non-empty list of mesh files")
    _check_extra_keys(source, "shape", shape, kind)

    try:
        meshes = [g.mesh(folder) for g in visual]
    except ValueError as exc:
        raise SpecError(source, "shape", str(exc)) from exc
    mesh = trimesh.util.concatenate(meshes) if len(meshes) > 1 else meshes[0]
    if not mesh.is_watertight:
        raise SpecError(source, "shape.file" if kind == "mesh" else "shape",
                        "mesh is not watertight (mass properties need a closed surface)")
    if mesh.volume < 0:
        mesh.invert()
    if kind == "mesh" and collision is visual:
        ratio = mesh.convex_hull.volume / mesh.volume
        if ratio > CONCAVE_RATIO:
            raise SpecError(source, "shape.collision",
                            f"mesh is concave (hull/volume {ratio:.3f}); list convex parts "
                            "(graspsim objects import decomposes it)")
    mass, density = _mass_or_density(source, data)
    try:
        mass, com, inertia = mesh_mass_properties(mesh, mass, density)
    except ValueError as exc:
        raise SpecError(source, "shape", str(exc)) from exc
    offset = -com
    mesh.apply_translation(offset)
    visual = tuple(g.shifted(offset) for g in visual)
    collision = tuple(g.shifted(offset) for g in collision)
    if collision is visual or kind != "mesh":
        contact_vertices = np.asarray(mesh.vertices)
    else:  # the table touches the convex parts, which V-HACD makes slightly larger
        try:
            contact_vertices = np.vstack([g.mesh(folder).vertices for g in collision])
        except ValueError as exc:
            raise SpecError(source, "shape.collision", str(exc)) from exc
    return (mesh, visual, collision, mass, np.zeros(3), inertia, folder / URDF_NAME,
            contact_vertices)


def _primitive_geom(source: Path, where: str, spec: object, posed: bool) -> Geometry:
    if not isinstance(spec, dict):
        raise SpecError(source, where, "expected a mapping")
    kind = spec.get("type")
    if kind not in PRIMITIVE_FIELDS:
        raise SpecError(source, f"{where}.type",
                        f"got {kind!r}, expected one of {', '.join(PRIMITIVE_FIELDS)}")
    params: dict[str, object] = {}
    for key in PRIMITIVE_FIELDS[kind]:
        if key == "size":
            value = FieldReader(source).vector(spec.get("size"), f"{where}.size", 3)
            if min(value) <= 0:
                raise SpecError(source, f"{where}.size", "every extent must be > 0 (metres)")
        else:
            value = FieldReader(source).number(spec.get(key), f"{where}.{key}", positive=True)
        params[key] = value
    xyz = rpy = (0.0, 0.0, 0.0)
    if posed:
        xyz = FieldReader(source).vector(spec.get("xyz", [0, 0, 0]), f"{where}.xyz", 3)
        rpy = FieldReader(source).vector(spec.get("rpy", [0, 0, 0]), f"{where}.rpy", 3)
        extra = set(spec) - {"type", "xyz", "rpy", *PRIMITIVE_FIELDS[kind]}
        if extra:
            raise SpecError(source, f"{where}.{sorted(extra)[0]}", "unknown field")
    return Geometry(kind, xyz, rpy, **params)


def _mesh_geom(source: Path, where: str, filename: object, scale: object) -> Geometry:
    if not isinstance(filename, str) or not filename:
        raise SpecError(source, where, "expected a mesh file name (relative to object.yaml)")
    path = source.parent / filename
    if not path.is_file():
        raise SpecError(source, where, f"no such file: {path}")
    if path.suffix.lower() not in (".obj", ".stl", ".ply"):
        raise SpecError(source, where, "mesh must be .obj, .stl or .ply")
    scale = FieldReader(source).number(scale, "shape.scale", positive=True)
    return Geometry("mesh", filename=filename, mesh_path=path, scale=(scale, scale, scale))


def _check_extra_keys(source: Path, where: str, shape: dict, kind: str) -> None:
    allowed = {"type"}
    if kind in PRIMITIVE_FIELDS:
        allowed |= set(PRIMITIVE_FIELDS[kind])
    elif kind == "compound":
        allowed |= {"parts"}
    else:
        allowed |= {"file", "scale", "collision"}
    extra = sorted(set(shape) - allowed)
    if extra:
        raise SpecError(source, f"{where}.{extra[0]}", f"unknown field for a {kind}")


def _urdf_shape(source: Path, shape: dict, data: dict):
    from graspsim.scene.urdf import read_urdf_geometry

    if "mass" in data or "density" in data:
        field_name = "mass" if "mass" in data else "density"
        raise SpecError(source, field_name, "a referenced URDF carries its own <inertial>")
    _check_extra_keys_urdf(source, shape)
    filename = shape.get("file")
    if not isinstance(filename, str) or not filename:
        raise SpecError(source, "shape.file", "expected a URDF file name")
    path = (source.parent / filename).resolve()
    if not path.is_file():
        raise SpecError(source, "shape.file", f"no such file: {path}")
    geoms, mass, com, inertia = read_urdf_geometry(path)
    try:
        meshes = [g.mesh(path.parent) for g in geoms]
    except ValueError as exc:
        raise SpecError(path, "collision", str(exc)) from exc
    mesh = trimesh.util.concatenate(meshes) if len(meshes) > 1 else meshes[0]
    return (mesh, tuple(geoms), tuple(geoms), mass, com, inertia, path,
            np.asarray(mesh.vertices))


def _check_extra_keys_urdf(source: Path, shape: dict) -> None:
    extra = sorted(set(shape) - {"type", "file"})
    if extra:
        raise SpecError(source, f"shape.{extra[0]}", "unknown field for a urdf shape")


# ----------------------------------------------------------------------------- fields


def _read_yaml(source: Path) -> dict:
    return read_yaml_mapping(source, "object spec")


def _mass_or_density(source: Path, data: dict) -> tuple[float | None, float | None]:
    has_mass, has_density = "mass" in data, "density" in data
    if has_mass == has_density:
        raise SpecError(source, "mass", "give exactly one of mass (kg) or density (kg/m^3)")
    if has_mass:
        return FieldReader(source).number(data["mass"], "mass", positive=True), None
    return None, FieldReader(source).number(data["density"], "density", positive=True)


def _check_inertia(source: Path, inertia: np.ndarray) -> None:
    eig = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
    if not np.all(eig > 0):
        raise SpecError(source, "shape", f"inertia is not positive definite (eigenvalues {eig})")


def _friction(source: Path, value: object) -> tuple[float, float, float]:
    if not isinstance(value, dict):
        raise SpecError(source, "friction", "missing or not a mapping {lateral, spinning, rolling}")
    extra = sorted(set(value) - {"lateral", "spinning", "rolling"})
    if extra:
        raise SpecError(source, f"friction.{extra[0]}", "unknown field")
    if "lateral" not in value:
        raise SpecError(source, "friction.lateral", "missing (Coulomb coefficient, >= 0)")
    out = []
    for key in ("lateral", "spinning", "rolling"):
        number = FieldReader(source).number(value.get(key, 0.0), f"friction.{key}")
        if number < 0:
            raise SpecError(source, f"friction.{key}", f"must be >= 0, got {number:g}")
        out.append(number)
    return tuple(out)


def _grasp_types(source: Path, value: object) -> tuple[str, ...]:
    if value is None:
        raise SpecError(source, "grasp_types", f"missing (a list from {', '.join(GRASP_TYPES)})")
    if not isinstance(value, list):
        raise SpecError(source, "grasp_types", "expected a list")
    for i, item in enumerate(value):
        if item not in GRASP_TYPES:
            raise SpecError(source, f"grasp_types[{i}]",
                            f"unknown grasp type {item!r} (known: {', '.join(GRASP_TYPES)})")
    return tuple(value)


def _rest_pose(source: Path, value: object, vertices: np.ndarray):
    if not isinstance(value, dict):
        raise SpecError(source, "rest", "expected a mapping {rpy: [r, p, y], xy: [x, y]}")
    extra = sorted(set(value) - {"rpy", "xy"})
    if extra:
        raise SpecError(source, f"rest.{extra[0]}", "unknown field (z is computed)")
    rpy = FieldReader(source).vector(value.get("rpy", [0, 0, 0]), "rest.rpy", 3)
    xy = FieldReader(source).vector(value.get("xy", [0, 0]), "rest.xy", 2)
    rotated = vertices @ rpy_to_matrix(rpy).T
    z = -float(rotated[:, 2].min())
    return (float(xy[0]), float(xy[1]), z), rpy_to_quat(rpy)


def _color(source: Path, value: object) -> tuple[float, float, float, float]:
    rgba = FieldReader(source).vector(value, "color", 4)
    if min(rgba) < 0 or max(rgba) > 1:
        raise SpecError(source, "color", "rgba components must lie in [0, 1]")
    return rgba


__all__ = ["ObjectSpec", "load_object", "list_objects", "parse_object"]
