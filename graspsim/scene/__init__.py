"""Object library: object specs (YAML) → validated ObjectSpec, generated URDF, mesh import.

Model description only: nothing here imports pybullet (decomposition and rendering live in
``graspsim.sim``). Object frame: origin at the centre of mass. The names below load on first
use, so ``graspsim --help`` does not pay for trimesh.
"""

from __future__ import annotations

__all__ = ["ObjectSpec", "list_objects", "load_object"]


def __getattr__(name: str):
    if name in __all__:
        from graspsim.scene import spec

        return getattr(spec, name)
    raise AttributeError(f"module 'graspsim.scene' has no attribute {name!r}")
