"""Link geometry for logging: the visual shapes of a URDF as one triangle mesh per link."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from graspsim.errors import SpecError
from graspsim.model.urdf import read_urdf

DEFAULT_RGBA = (0.75, 0.75, 0.78, 1.0)


@dataclass(frozen=True)
class LinkMesh:
    """The visual geometry of one link, in the link frame, with one colour."""

    link: str
    vertices: np.ndarray  # (V, 3) float32
    faces: np.ndarray  # (F, 3) uint32
    normals: np.ndarray  # (V, 3) float32
    rgba: tuple[float, float, float, float]


def urdf_link_meshes(urdf_path: str | Path) -> list[LinkMesh]:
    """One merged visual mesh per URDF link (links without visuals are left out)."""
    path = Path(urdf_path)
    out = []
    for link in read_urdf(path, strict_shapes=False).links.values():
        parts, rgba = [], None
        for shape in link.visuals:
            try:
                parts.append(shape.geometry.mesh(path.parent))
            except ValueError as exc:
                raise SpecError(path, "visual.mesh", f"{shape.geometry.mesh_path}: {exc}") from exc
            rgba = rgba or shape.rgba
        if not parts:
            continue
        merged = trimesh.util.concatenate(parts) if len(parts) > 1 else parts[0]
        out.append(LinkMesh(link.name, np.asarray(merged.vertices, dtype=np.float32),
                            np.asarray(merged.faces, dtype=np.uint32),
                            np.asarray(merged.vertex_normals, dtype=np.float32),
                            rgba or DEFAULT_RGBA))
    return out
