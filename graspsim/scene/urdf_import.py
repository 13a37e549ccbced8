"""Objects that come as a URDF + meshes: read mass and friction from the URDF, import its mesh.

A single-link URDF (no joints) with a mesh collision (or visual) shape. The mesh goes through
the same checks and repairs as ``objects import mesh.obj``; the mass comes from
``<inertial><mass>`` and the friction from PyBullet's ``<contact>`` extension
(``lateral_friction``, ``spinning_friction``, ``rolling_friction``) when given. The object's
inertia is recomputed from the closed mesh at uniform density; the URDF's own tensor is
compared with it and the difference reported.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from graspsim.errors import SpecError
from graspsim.model.urdf import read_urdf
from graspsim.scene.importer import DEFAULT_FRICTION, import_mesh

FRICTION_TAGS = ("lateral_friction", "spinning_friction", "rolling_friction")


def _friction(path: Path, link_name: str) -> tuple[tuple[float, float, float], bool]:
    """(lateral, spinning, rolling) from the link's ``<contact>``, defaults where absent."""
    root = ET.parse(path).getroot()
    values = list(DEFAULT_FRICTION)
    found = False
    for link in root.iter("link"):
        if link.get("name") != link_name:
            continue
        contact = link.find("contact")
        if contact is None:
            break
        for i, tag in enumerate(FRICTION_TAGS):
            el = contact.find(tag)
            if el is None:
                continue
            try:
                v = float(el.get("value", ""))
            except ValueError:
                raise SpecError(path, f"link {link_name}.contact.{tag}",
                                f"expected a number, got {el.get('value')!r}") from None
            if not (np.isfinite(v) and v >= 0):
                raise SpecError(path, f"link {link_name}.contact.{tag}", f"must be >= 0, got {v}")
            values[i] = v
            found = True
    return (values[0], values[1], values[2]), found


def import_urdf_object(path: str | Path, name: str, mass: float | None = None,
                       out_dir: str | Path | None = None, overwrite: bool = False,
                       decompose=None, grasp_types: tuple[str, ...] = (),
                       allow_concave: bool = False):
    """Import a single-link URDF object; returns (spec, notes) like :func:`import_mesh`."""
    path = Path(path)
    model = read_urdf(path, strict_shapes=False)
    if model.joints:
        raise SpecError(path, "joint", f"{len(model.joints)} joint(s): only single-link "
                        "(rigid) objects can be imported")
    link = model.links[model.root]
    shapes = [s for s in (*link.collisions, *link.visuals) if s.geometry.type == "mesh"]
    if not shapes:
        raise SpecError(path, f"link {link.name}", "no mesh collision or visual shape to import")
    geom = shapes[0].geometry  # scaled, then turned by its origin rpy, as the URDF places it
    scale = np.asarray(geom.scale, dtype=float)  # per axis: the mesh is scaled on import
    notes = []
    if mass is None:
        if link.inertial is None:
            raise SpecError(path, f"link {link.name}.inertial", "no mass in the URDF: give "
                            "--mass")
        mass = float(link.inertial.mass)
        notes.append(f"mass {mass:g} kg from the URDF")
    friction, found = _friction(path, link.name)
    if found:
        notes.append("friction from the URDF")
    spec, mesh_notes = import_mesh(geom.mesh_path, name, mass, scale=tuple(float(v) for v in scale),
                                   out_dir=out_dir, grasp_types=grasp_types, friction=friction,
                                   description=f"imported from {path.name}",
                                   overwrite=overwrite, decompose=decompose,
                                   allow_concave=allow_concave, rpy=geom.rpy)
    if link.inertial is not None:
        given = np.asarray(link.inertial.inertia, dtype=float)
        ours = np.asarray(spec.inertia, dtype=float)
        diff = float(np.linalg.norm(given - ours) / max(np.linalg.norm(ours), 1e-12))
        notes.append(f"inertia from the closed mesh at uniform density ({100 * diff:.0f} % "
                     "from the URDF's tensor)")
    return spec, (*mesh_notes, *notes)
