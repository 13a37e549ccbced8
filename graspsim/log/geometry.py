"""Link geometry for logging: the visual shapes of a URDF as one triangle mesh per link."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from graspsim.errors import SpecError
from graspsim.scene.geometry import load_mesh_file, pose_matrix, primitive_mesh

DEFAULT_RGBA = (0.75, 0.75, 0.78, 1.0)


@dataclass(frozen=True)
class LinkMesh:
    """The visual geometry of one link, in the link frame, with one colour."""

    link: str
    vertices: np.ndarray  # (V, 3) float32
    faces: np.ndarray  # (F, 3) uint32
    normals: np.ndarray  # (V, 3) float32
    rgba: tuple[float, float, float, float]


def _floats(text: str | None, default: str) -> list[float]:
    return [float(v) for v in (text or default).split()]


def _shape_mesh(geometry: ET.Element, base_dir: Path, source: Path) -> trimesh.Trimesh | None:
    child = list(geometry)[0] if len(geometry) else None
    if child is None:
        return None
    if child.tag == "box":
        return primitive_mesh("box", {"size": _floats(child.get("size"), "0 0 0")})
    if child.tag == "sphere":
        return primitive_mesh("sphere", {"radius": float(child.get("radius", "0"))})
    if child.tag in ("cylinder", "capsule"):
        return primitive_mesh(child.tag, {"radius": float(child.get("radius", "0")),
                                          "length": float(child.get("length", "0"))})
    if child.tag == "mesh":
        path = base_dir / child.get("filename", "").removeprefix("package://")
        try:
            mesh = load_mesh_file(path)
        except ValueError as exc:
            raise SpecError(source, "visual.mesh", f"{path}: {exc}") from exc
        mesh.apply_scale(_floats(child.get("scale"), "1 1 1"))
        return mesh
    return None


def urdf_link_meshes(urdf_path: str | Path) -> list[LinkMesh]:
    """One merged visual mesh per URDF link (links without visuals are left out)."""
    path = Path(urdf_path)
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise SpecError(path, None, f"cannot parse URDF: {exc}") from exc
    named = {m.get("name"): m.find("color") for m in root.findall("material")}
    out = []
    for link in root.findall("link"):
        parts, rgba = [], None
        for visual in link.findall("visual"):
            geometry = visual.find("geometry")
            mesh = _shape_mesh(geometry, path.parent, path) if geometry is not None else None
            if mesh is None:
                continue
            origin = visual.find("origin")
            xyz = _floats(origin.get("xyz") if origin is not None else None, "0 0 0")
            rpy = _floats(origin.get("rpy") if origin is not None else None, "0 0 0")
            mesh.apply_transform(pose_matrix(xyz, rpy))
            parts.append(mesh)
            material = visual.find("material")
            if rgba is None and material is not None:
                color = material.find("color")
                color = color if color is not None else named.get(material.get("name"))
                if color is not None:
                    rgba = tuple(_floats(color.get("rgba"), "0.75 0.75 0.78 1"))
        if not parts:
            continue
        merged = trimesh.util.concatenate(parts) if len(parts) > 1 else parts[0]
        out.append(LinkMesh(link.get("name"), np.asarray(merged.vertices, dtype=np.float32),
                            np.asarray(merged.faces, dtype=np.uint32),
                            np.asarray(merged.vertex_normals, dtype=np.float32),
                            rgba or DEFAULT_RGBA))
    return out
